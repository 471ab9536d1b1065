//! Tables of one value against time: reading them from two-column CSV text and linear
//! interpolation (held constant beyond the ends).

use multiaxle_vehicle::FileError;

/// A function of time given by samples, interpolated linearly and held constant before the
/// first and after the last sample.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeTable {
    t_s: Vec<f64>,
    values: Vec<f64>,
}

/// Why a table cannot be built from samples.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    /// No samples at all.
    #[error("the table has no rows")]
    Empty,
    /// A time or value is NaN or infinite.
    #[error("row {row}: the numbers must be finite")]
    NotFinite {
        /// 0-based sample index.
        row: usize,
    },
    /// Times do not increase strictly.
    #[error("row {row}: time {t_s} s does not increase over the previous row")]
    NotIncreasing {
        /// 0-based sample index.
        row: usize,
        /// The offending time \[s\].
        t_s: f64,
    },
    /// The time and value columns have different lengths.
    #[error("{times} times but {values} values")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of values.
        values: usize,
    },
}

impl TimeTable {
    /// A table from (time \[s\], value) pairs; times must increase strictly.
    pub fn new(samples: &[(f64, f64)]) -> Result<Self, TableError> {
        let (t, v): (Vec<f64>, Vec<f64>) = samples.iter().copied().unzip();
        Self::from_columns(t, v)
    }

    /// A table from a time column \[s\] and a value column of the same length.
    pub fn from_columns(t_s: Vec<f64>, values: Vec<f64>) -> Result<Self, TableError> {
        if t_s.len() != values.len() {
            return Err(TableError::LengthMismatch {
                times: t_s.len(),
                values: values.len(),
            });
        }
        if t_s.is_empty() {
            return Err(TableError::Empty);
        }
        for (row, (t, v)) in t_s.iter().zip(values.iter()).enumerate() {
            if !(t.is_finite() && v.is_finite()) {
                return Err(TableError::NotFinite { row });
            }
            if row > 0 && *t <= t_s[row - 1] {
                return Err(TableError::NotIncreasing { row, t_s: *t });
            }
        }
        Ok(Self { t_s, values })
    }

    /// A constant.
    pub fn constant(value: f64) -> Self {
        Self {
            t_s: vec![0.0],
            values: vec![if value.is_finite() { value } else { 0.0 }],
        }
    }

    /// The value at time `t_s` \[s\].
    pub fn at(&self, t_s: f64) -> f64 {
        let n = self.t_s.len();
        if n == 1 || t_s <= self.t_s[0] || t_s.is_nan() {
            return self.values[0];
        }
        if t_s >= self.t_s[n - 1] {
            return self.values[n - 1];
        }
        // First sample strictly after t (exists: t < last time).
        let i = self.t_s.partition_point(|&x| x <= t_s);
        let (t0, t1) = (self.t_s[i - 1], self.t_s[i]);
        let (v0, v1) = (self.values[i - 1], self.values[i]);
        v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)
    }

    /// The slope d(value)/dt at `t_s` \[value/s\]: that of the segment containing t, zero
    /// outside the table.
    pub fn slope(&self, t_s: f64) -> f64 {
        let n = self.t_s.len();
        if n == 1 || !(t_s > self.t_s[0] && t_s < self.t_s[n - 1]) {
            return 0.0;
        }
        let i = self.t_s.partition_point(|&x| x <= t_s);
        (self.values[i] - self.values[i - 1]) / (self.t_s[i] - self.t_s[i - 1])
    }

    /// Time of the first and of the last sample \[s\].
    pub fn span_s(&self) -> (f64, f64) {
        (self.t_s[0], self.t_s[self.t_s.len() - 1])
    }

    /// The samples as (time \[s\], value) pairs.
    pub fn samples(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t_s.iter().copied().zip(self.values.iter().copied())
    }
}

/// Reads a two-column CSV table: an optional header line whose first two names are
/// `expected_header` (e.g. `["t_s", "delta1_rad"]`), then one `time, value` row per line.
/// Blank lines and lines starting with `#` are skipped; extra columns are an error (a file
/// with three columns was probably meant for something else). Errors name `file` and the
/// 1-based line.
pub fn parse_csv(
    file: &str,
    text: &str,
    expected_header: [&str; 2],
) -> Result<TimeTable, FileError> {
    let err = |line: usize, message: String| FileError {
        file: file.to_string(),
        field: String::new(),
        position: Some((line, 1)),
        message,
    };
    let mut samples = Vec::new();
    let mut lines = Vec::new();
    let mut seen_data = false;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if !seen_data && cells.iter().any(|c| c.parse::<f64>().is_err()) {
            // The header: must name the expected columns, so that a swapped file is caught.
            if cells.len() != 2 || cells[0] != expected_header[0] || cells[1] != expected_header[1]
            {
                return Err(err(
                    line_no,
                    format!(
                        "expected the header `{}, {}` (or numbers), found `{line}`",
                        expected_header[0], expected_header[1]
                    ),
                ));
            }
            seen_data = true;
            continue;
        }
        seen_data = true;
        if cells.len() != 2 {
            return Err(err(
                line_no,
                format!(
                    "expected 2 columns ({}, {}), found {}",
                    expected_header[0],
                    expected_header[1],
                    cells.len()
                ),
            ));
        }
        let mut nums = [0.0; 2];
        for (k, c) in cells.iter().enumerate() {
            nums[k] = c
                .parse::<f64>()
                .map_err(|_| err(line_no, format!("`{c}` is not a number")))?;
        }
        samples.push((nums[0], nums[1]));
        lines.push(line_no);
    }
    TimeTable::new(&samples).map_err(|e| {
        let line = match e {
            TableError::NotFinite { row } | TableError::NotIncreasing { row, .. } => lines[row],
            _ => text.lines().count().max(1),
        };
        err(line, e.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds() {
        let t = TimeTable::new(&[(0.0, 0.0), (1.0, 2.0), (3.0, 2.0)]).unwrap();
        assert_eq!(t.at(-1.0), 0.0);
        assert_eq!(t.at(0.5), 1.0);
        assert_eq!(t.at(1.0), 2.0);
        assert_eq!(t.at(10.0), 2.0);
        assert_eq!(t.slope(0.5), 2.0);
        assert_eq!(t.slope(2.0), 0.0);
        assert!(TimeTable::new(&[(0.0, 0.0), (0.0, 1.0)]).is_err());
        assert!(TimeTable::new(&[]).is_err());
    }

    #[test]
    fn csv_errors_name_the_line() {
        let e = parse_csv(
            "a.csv",
            "t_s, delta1_rad\n0, 0\n1, x\n",
            ["t_s", "delta1_rad"],
        )
        .unwrap_err();
        assert_eq!(e.position, Some((3, 1)));
        let e = parse_csv("a.csv", "t_s, speed\n0, 0\n", ["t_s", "delta1_rad"]).unwrap_err();
        assert!(e.message.contains("delta1_rad"), "{}", e.message);
        let e = parse_csv("a.csv", "0, 0\n2, 1\n1, 1\n", ["t_s", "v"]).unwrap_err();
        assert_eq!(e.position, Some((3, 1)));
        let ok = parse_csv("a.csv", "# comment\n0, 0\n2, 1\n", ["t_s", "v"]).unwrap();
        assert_eq!(ok.at(1.0), 0.5);
    }
}
