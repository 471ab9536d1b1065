//! Reading and writing `.tir` tire property files (the TNO / ADAMS format of MF 5.2 files).
//!
//! The format, as far as this reader takes it:
//! - `[SECTION]` headers; every entry belongs to the section above it;
//! - `KEY = value` entries, the value a number or a quoted string (`'…'` or `"…"`);
//! - `$` and `!` start a comment that runs to the end of the line (outside quotes);
//! - a `{column names}` line starts a table; the lines after it that hold only numbers are
//!   its rows (kept as read, not unit-converted; the MF model does not use them);
//! - `[UNITS]` names the units of LENGTH, FORCE, ANGLE, MASS, TIME (and PRESSURE). The
//!   dimensional entries (radii, widths, FNOMIN, VERTICAL_STIFFNESS, VERTICAL_DAMPING,
//!   LONGVL, mass and inertia) are converted to SI on reading, and the \[UNITS\] section is
//!   rewritten to SI, so a parsed file always holds SI numbers. The Magic Formula
//!   coefficients are dimensionless (normalised by FNOMIN and UNLOADED_RADIUS, angles in
//!   radians), so they are never converted.
//!
//! Every error names the file, the 1-based line and the key.

use crate::TireError;

/// A value in a `.tir` file.
#[derive(Clone, Debug, PartialEq)]
pub enum TirValue {
    /// A number (SI after reading, see the module doc).
    Number(f64),
    /// A quoted string, without its quotes.
    Text(String),
}

/// One `KEY = value` line.
#[derive(Clone, Debug, PartialEq)]
pub struct TirEntry {
    /// The key, upper case as in the file.
    pub key: String,
    /// The value.
    pub value: TirValue,
    /// 1-based line number in the file it was read from (0 if built in code).
    pub line: usize,
}

/// One `[SECTION]`.
#[derive(Clone, Debug, PartialEq)]
pub struct TirSection {
    /// Section name without brackets, upper case.
    pub name: String,
    /// 1-based line of the header.
    pub line: usize,
    /// Entries in file order.
    pub entries: Vec<TirEntry>,
    /// Table header (`{…}` line, without braces), if the section has a table.
    pub table_header: Option<String>,
    /// Table rows.
    pub table: Vec<Vec<f64>>,
}

/// A parsed `.tir` file.
#[derive(Clone, Debug, PartialEq)]
pub struct TirFile {
    /// The file's name as given to [`TirFile::parse`] (for error messages).
    pub file: String,
    /// Number of lines in the source.
    pub lines: usize,
    /// Sections in file order.
    pub sections: Vec<TirSection>,
}

/// Physical dimension of a key, for unit conversion.
#[derive(Clone, Copy)]
enum Dim {
    Length,
    Force,
    Stiffness,
    Damping,
    Speed,
    Mass,
    Inertia,
}

/// Dimensional keys of MF 5.2 files (everything else is dimensionless or an angle in rad).
fn dimension(key: &str) -> Option<Dim> {
    Some(match key {
        "UNLOADED_RADIUS" | "WIDTH" | "RIM_RADIUS" | "RIM_WIDTH" => Dim::Length,
        "FNOMIN" => Dim::Force,
        "VERTICAL_STIFFNESS" => Dim::Stiffness,
        "VERTICAL_DAMPING" => Dim::Damping,
        "LONGVL" | "VXLOW" => Dim::Speed,
        "MASS" => Dim::Mass,
        "IXX" | "IYY" => Dim::Inertia,
        _ => return None,
    })
}

/// Factors to SI of the units named in \[UNITS\].
#[derive(Clone, Copy, Debug)]
struct Units {
    length: f64,
    force: f64,
    mass: f64,
    time: f64,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            length: 1.0,
            force: 1.0,
            mass: 1.0,
            time: 1.0,
        }
    }
}

impl Units {
    fn factor(&self, d: Dim) -> f64 {
        match d {
            Dim::Length => self.length,
            Dim::Force => self.force,
            Dim::Stiffness => self.force / self.length,
            Dim::Damping => self.force * self.time / self.length,
            Dim::Speed => self.length / self.time,
            Dim::Mass => self.mass,
            Dim::Inertia => self.mass * self.length * self.length,
        }
    }
}

/// SI factor of a unit name, by quantity; `None` if unknown. Names as TNO and ADAMS files
/// write them, case-insensitive.
fn unit_factor(quantity: &str, unit: &str) -> Option<f64> {
    let u = unit.to_ascii_lowercase();
    let u = u.as_str();
    Some(match quantity {
        "LENGTH" => match u {
            "meter" | "meters" | "metre" | "m" => 1.0,
            "millimeter" | "millimeters" | "millimetre" | "mm" => 1e-3,
            "centimeter" | "centimeters" | "centimetre" | "cm" => 1e-2,
            "kilometer" | "km" => 1e3,
            "inch" | "inches" | "in" => 0.0254,
            "foot" | "feet" | "ft" => 0.3048,
            _ => return None,
        },
        "FORCE" => match u {
            "newton" | "newtons" | "n" => 1.0,
            "kilonewton" | "kn" | "kilo_newton" => 1e3,
            "pound_force" | "lbf" => 4.448_221_615_260_5,
            "kg_force" | "kgf" | "kilogram_force" => 9.806_65,
            _ => return None,
        },
        "MASS" => match u {
            "kg" | "kilogram" | "kilograms" => 1.0,
            "gram" | "grams" | "g" => 1e-3,
            "tonne" | "t" | "megagram" => 1e3,
            "pound_mass" | "lbm" | "lb" => 0.453_592_37,
            _ => return None,
        },
        "TIME" => match u {
            "second" | "seconds" | "sec" | "s" => 1.0,
            "millisecond" | "milliseconds" | "ms" => 1e-3,
            "minute" | "minutes" | "min" => 60.0,
            "hour" | "hours" | "h" => 3600.0,
            _ => return None,
        },
        // No MF 5.2 entry is an angle or a pressure, but the units must still be known ones.
        "ANGLE" => match u {
            "radian" | "radians" | "rad" => 1.0,
            "degree" | "degrees" | "deg" => std::f64::consts::PI / 180.0,
            _ => return None,
        },
        "PRESSURE" => match u {
            "pascal" | "pa" => 1.0,
            "kpa" | "kilopascal" => 1e3,
            "bar" => 1e5,
            "psi" => 6_894.757_293_168,
            _ => return None,
        },
        _ => return None,
    })
}

/// SI unit names written by [`TirFile::write`].
fn si_unit(quantity: &str) -> Option<&'static str> {
    Some(match quantity {
        "LENGTH" => "meter",
        "FORCE" => "newton",
        "ANGLE" => "radians",
        "MASS" => "kg",
        "TIME" => "second",
        "PRESSURE" => "pascal",
        _ => return None,
    })
}

/// Cuts a `$` or `!` comment that is not inside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None => match c {
                '\'' | '"' => quote = Some(c),
                '$' | '!' => return &line[..i],
                _ => {}
            },
        }
    }
    line
}

fn is_key(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The error for line `line` (1-based) of `file`, at `key`.
fn tir_error(file: &str, line: usize, key: &str, message: String) -> TireError {
    TireError::Tir {
        file: file.into(),
        line,
        key: key.into(),
        message,
    }
}

/// A `[NAME]` header on line `n` (`rest` follows the `[`): a new, empty section, named in
/// upper case; a name already in `sections` is an error.
fn parse_section_header(
    file: &str,
    n: usize,
    line: &str,
    rest: &str,
    sections: &[TirSection],
) -> Result<TirSection, TireError> {
    let err = |line: usize, key: &str, message: String| tir_error(file, line, key, message);
    let name = rest.strip_suffix(']').map(str::trim).filter(|s| is_key(s));
    let Some(name) = name else {
        return Err(err(
            n,
            line,
            "malformed section header: expected [NAME]".into(),
        ));
    };
    let name = name.to_ascii_uppercase();
    if sections.iter().any(|s| s.name == name) {
        return Err(err(n, &name, "section appears twice".into()));
    }
    Ok(TirSection {
        name,
        line: n,
        entries: Vec::new(),
        table_header: None,
        table: Vec::new(),
    })
}

/// A `{column names}` table header on line `n` (`rest` follows the `{`): the trimmed
/// column names; a section holds at most one table.
fn parse_table_header(
    file: &str,
    n: usize,
    first_word: &str,
    rest: &str,
    section: &TirSection,
) -> Result<String, TireError> {
    let err = |line: usize, key: &str, message: String| tir_error(file, line, key, message);
    let Some(header) = rest.strip_suffix('}') else {
        return Err(err(
            n,
            first_word,
            "malformed table header: expected {column names}".into(),
        ));
    };
    if section.table_header.is_some() {
        return Err(err(
            n,
            first_word,
            format!("second table in section [{}]", section.name),
        ));
    }
    Ok(header.trim().to_string())
}

/// A `KEY = value` line `n` (`key` and `value` are the text either side of the first
/// `=`): the key in upper case and a quoted text or a finite number, not yet converted to
/// SI; a key already in `section` is an error.
fn parse_entry(
    file: &str,
    n: usize,
    key: &str,
    value: &str,
    section: &TirSection,
) -> Result<TirEntry, TireError> {
    let err = |line: usize, key: &str, message: String| tir_error(file, line, key, message);
    let key = key.trim();
    if !is_key(key) {
        return Err(err(
            n,
            key,
            "malformed line: the key must be a name (letters, digits, _)".into(),
        ));
    }
    let key = key.to_ascii_uppercase();
    let value = value.trim();
    let value = if let Some(q) = value.chars().next().filter(|c| *c == '\'' || *c == '"') {
        let inner = &value[1..];
        match inner.strip_suffix(q) {
            Some(s) if !s.contains(q) => TirValue::Text(s.to_string()),
            _ => {
                return Err(err(
                    n,
                    &key,
                    format!("malformed line: unterminated or stray quote in `{value}`"),
                ))
            }
        }
    } else {
        match value.parse::<f64>() {
            Ok(v) if v.is_finite() => TirValue::Number(v),
            _ => {
                return Err(err(
                    n,
                    &key,
                    format!(
                        "malformed line: `{value}` is neither a finite number nor a quoted string"
                    ),
                ))
            }
        }
    };
    if section.entries.iter().any(|e| e.key == key) {
        return Err(err(
            n,
            &key,
            format!("key appears twice in section [{}]", section.name),
        ));
    }
    Ok(TirEntry {
        key,
        value,
        line: n,
    })
}

/// Any other line `n`: a table row, which must be finite numbers only and come after the
/// section's table header.
fn parse_table_row(
    file: &str,
    n: usize,
    first_word: &str,
    line: &str,
    section: &TirSection,
) -> Result<Vec<f64>, TireError> {
    let row: Result<Vec<f64>, _> = line.split_whitespace().map(str::parse::<f64>).collect();
    match row {
        Ok(row) if section.table_header.is_some() && row.iter().all(|v| v.is_finite()) => Ok(row),
        _ => Err(tir_error(
            file,
            n,
            first_word,
            "malformed line: expected `KEY = value`, a [SECTION] or a table row".into(),
        )),
    }
}

impl TirFile {
    /// Parses `text`; `file` is the name used in error messages.
    pub fn parse(file: &str, text: &str) -> Result<Self, TireError> {
        let mut sections: Vec<TirSection> = Vec::new();
        let mut lines = 0;
        for (i, raw) in text.lines().enumerate() {
            let n = i + 1;
            lines = n;
            let line = strip_comment(raw).trim();
            if line.is_empty() {
                continue;
            }
            let first_word: String = line
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '=')
                .collect();
            if let Some(rest) = line.strip_prefix('[') {
                let section = parse_section_header(file, n, line, rest, &sections)?;
                sections.push(section);
                continue;
            }
            let Some(section) = sections.last_mut() else {
                return Err(tir_error(
                    file,
                    n,
                    &first_word,
                    "entry before the first [SECTION] header".into(),
                ));
            };
            if let Some(rest) = line.strip_prefix('{') {
                section.table_header =
                    Some(parse_table_header(file, n, &first_word, rest, section)?);
                continue;
            }
            if let Some((key, value)) = line.split_once('=') {
                let entry = parse_entry(file, n, key, value, section)?;
                section.entries.push(entry);
                continue;
            }
            let row = parse_table_row(file, n, &first_word, line, section)?;
            section.table.push(row);
        }
        let mut parsed = TirFile {
            file: file.into(),
            lines,
            sections,
        };
        parsed.convert_units()?;
        Ok(parsed)
    }

    /// Converts the dimensional entries to SI and rewrites \[UNITS\] to SI names.
    fn convert_units(&mut self) -> Result<(), TireError> {
        let mut units = Units::default();
        if let Some(sec) = self.sections.iter_mut().find(|s| s.name == "UNITS") {
            for e in &mut sec.entries {
                let TirValue::Text(name) = &e.value else {
                    return Err(TireError::Tir {
                        file: self.file.clone(),
                        line: e.line,
                        key: e.key.clone(),
                        message: "a unit must be a quoted name".into(),
                    });
                };
                let Some(f) = unit_factor(&e.key, name) else {
                    let message = if si_unit(&e.key).is_some() {
                        format!("unknown unit '{name}'")
                    } else {
                        format!("unknown quantity (expected LENGTH, FORCE, ANGLE, MASS, TIME or PRESSURE) with unit '{name}'")
                    };
                    return Err(TireError::Tir {
                        file: self.file.clone(),
                        line: e.line,
                        key: e.key.clone(),
                        message,
                    });
                };
                match e.key.as_str() {
                    "LENGTH" => units.length = f,
                    "FORCE" => units.force = f,
                    "MASS" => units.mass = f,
                    "TIME" => units.time = f,
                    _ => {}
                }
                if let Some(si) = si_unit(&e.key) {
                    e.value = TirValue::Text(si.into());
                }
            }
        }
        for sec in self.sections.iter_mut().filter(|s| s.name != "UNITS") {
            for e in &mut sec.entries {
                if let (Some(d), TirValue::Number(v)) = (dimension(&e.key), &mut e.value) {
                    *v *= units.factor(d);
                }
            }
        }
        Ok(())
    }

    /// The entry `key` in any section (MF keys are unique across sections), preferring
    /// `section`.
    pub fn entry(&self, section: &str, key: &str) -> Option<&TirEntry> {
        fn in_section<'a>(s: &'a TirSection, key: &str) -> Option<&'a TirEntry> {
            s.entries.iter().find(|e| e.key == key)
        }
        self.sections
            .iter()
            .find(|s| s.name == section)
            .and_then(|s| in_section(s, key))
            .or_else(|| self.sections.iter().find_map(|s| in_section(s, key)))
    }

    /// Where a missing key of `section` belongs: the section's header line, or the last
    /// line when the section is missing too.
    pub fn missing_line(&self, section: &str) -> usize {
        self.sections
            .iter()
            .find(|s| s.name == section)
            .map_or(self.lines.max(1), |s| s.line)
    }

    /// The number `key` of `section`, or an error naming the file, line and key.
    pub fn number(&self, section: &str, key: &str) -> Result<f64, TireError> {
        match self.entry(section, key) {
            Some(TirEntry {
                value: TirValue::Number(v),
                ..
            }) => Ok(*v),
            Some(e) => Err(TireError::Tir {
                file: self.file.clone(),
                line: e.line,
                key: key.into(),
                message: "must be a number".into(),
            }),
            None => Err(TireError::Tir {
                file: self.file.clone(),
                line: self.missing_line(section),
                key: key.into(),
                message: format!("missing required coefficient in section [{section}]"),
            }),
        }
    }

    /// The number `key`, or `default` if absent (an error if present but not a number).
    pub fn number_or(&self, section: &str, key: &str, default: f64) -> Result<f64, TireError> {
        match self.entry(section, key) {
            None => Ok(default),
            Some(_) => self.number(section, key),
        }
    }

    /// The text `key`, if present and a string.
    pub fn text(&self, section: &str, key: &str) -> Option<&str> {
        match self.entry(section, key) {
            Some(TirEntry {
                value: TirValue::Text(s),
                ..
            }) => Some(s),
            _ => None,
        }
    }

    /// Content for comparisons: (section, key, value) in file order, then the tables,
    /// without line numbers.
    pub fn content(&self) -> Vec<(String, String, TirValue)> {
        let mut out = Vec::new();
        for s in &self.sections {
            for e in &s.entries {
                out.push((s.name.clone(), e.key.clone(), e.value.clone()));
            }
            if let Some(h) = &s.table_header {
                out.push((
                    s.name.clone(),
                    format!("{{{h}}}"),
                    TirValue::Text(String::new()),
                ));
                for row in &s.table {
                    for v in row {
                        out.push((s.name.clone(), String::new(), TirValue::Number(*v)));
                    }
                }
            }
        }
        out
    }

    /// Writes the file in `.tir` syntax, SI units, numbers in shortest round-trip form
    /// (so that parsing the output gives back exactly the same numbers).
    pub fn write(&self) -> String {
        let mut out = String::new();
        out.push_str("$ written by multiaxle-tire; units SI\n");
        for s in &self.sections {
            out.push_str("$-------------------------------------------------------------------\n");
            out.push('[');
            out.push_str(&s.name);
            out.push_str("]\n");
            for e in &s.entries {
                let v = match &e.value {
                    TirValue::Number(v) => format_number(*v),
                    TirValue::Text(t) if t.contains('\'') => format!("\"{t}\""),
                    TirValue::Text(t) => format!("'{t}'"),
                };
                out.push_str(&format!("{:<26}= {}\n", e.key, v));
            }
            if let Some(h) = &s.table_header {
                out.push_str(&format!("{{{h}}}\n"));
                for row in &s.table {
                    let cells: Vec<String> = row.iter().map(|v| format_number(*v)).collect();
                    out.push_str(&cells.join("  "));
                    out.push('\n');
                }
            }
        }
        out
    }
}

/// Shortest decimal that parses back to exactly `v` (Rust's `Debug` for f64).
fn format_number(v: f64) -> String {
    format!("{v:?}")
}
