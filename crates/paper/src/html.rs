//! The self-contained HTML page: inline SVG, inline CSS, no scripts, no fonts, no network.

use std::fmt::Write as _;

use crate::claims::Claim;

/// One figure of the page.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// HTML id, e.g. `fig11b`.
    pub id: String,
    /// The SVG document.
    pub svg: String,
    /// Caption text (plain text; escaped when written).
    pub caption: String,
    /// Data files behind it, relative to the report folder.
    pub data: Vec<String>,
}

/// A section of the page: a heading, paragraphs and figures, then optional raw HTML (tables).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// HTML id.
    pub id: String,
    /// Heading.
    pub title: String,
    /// Plain-text paragraphs before the figures.
    pub paragraphs: Vec<String>,
    /// The figures.
    pub figures: Vec<Figure>,
    /// Trusted HTML after the figures (built with [`table`]).
    pub html: String,
}

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// An HTML table of plain-text cells (escaped), with a header row.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table><thead><tr>");
    for h in header {
        let _ = write!(s, "<th>{}</th>", esc(h));
    }
    s.push_str("</tr></thead><tbody>");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            let _ = write!(s, "<td>{}</td>", esc(c));
        }
        s.push_str("</tr>");
    }
    s.push_str("</tbody></table>");
    s
}

const CSS: &str = "
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;margin:0 auto;max-width:1180px;padding:0 24px 60px;color:#1d1d1f;line-height:1.45;font-size:16px}
h1{font-size:1.7em;margin:28px 0 6px}h2{font-size:1.35em;margin:38px 0 10px;border-bottom:2px solid #ddd;padding-bottom:4px}
h3{font-size:1.1em;margin:24px 0 8px}
p.lead{color:#444;margin-top:0}
table{border-collapse:collapse;margin:10px 0 18px;font-size:14px;width:100%}
th,td{border:1px solid #ccc;padding:5px 8px;text-align:left;vertical-align:top}
th{background:#f3f3f3}
td.yes{background:#e3f4e3;font-weight:600;color:#185c18;white-space:nowrap}td.no{background:#fbe4e4;font-weight:600;color:#8a1414;white-space:nowrap}
figure{margin:18px 0 26px}figure svg{max-width:100%;height:auto;display:block;border:1px solid #e4e4e4}
figcaption{font-size:14px;color:#333;margin-top:6px}figcaption code,p code{font-size:13px}
.grid{display:grid;grid-template-columns:1fr 1fr;gap:14px}
.note{background:#fff8e1;border-left:4px solid #f0b400;padding:8px 12px;margin:12px 0}
details pre{font-size:12px;background:#f7f7f7;padding:10px;overflow-x:auto;max-height:480px}
";

/// The whole page.
pub fn page(title: &str, intro: &[String], claims: &[Claim], sections: &[Section]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{}</title><style>{CSS}</style></head><body>\n<h1>{}</h1>\n",
        esc(title),
        esc(title)
    );
    for p in intro {
        let _ = writeln!(s, "<p class=\"lead\">{}</p>", esc(p));
    }
    s.push_str("<h2 id=\"claims\">Claims of the paper (SPEC §9), as measured</h2>\n<table id=\"claims-table\"><thead><tr><th>#</th><th>figure</th><th>the paper says</th><th>result</th><th>what we measured and why</th></tr></thead><tbody>\n");
    for c in claims {
        let _ = writeln!(
            s,
            "<tr id=\"claim-{}\"><td>{}</td><td>{}</td><td>{}</td><td class=\"{}\">{}</td><td>{}</td></tr>",
            esc(&c.id),
            esc(&c.id),
            esc(&c.figure),
            esc(&c.paper),
            if c.reproduced { "yes" } else { "no" },
            if c.reproduced { "reproduced" } else { "not reproduced" },
            esc(&c.reason)
        );
    }
    s.push_str("</tbody></table>\n<p>The numbers are also in <code>claims.json</code>; the data behind every figure is in <code>data/</code>.</p>\n");
    s.push_str("<nav><b>Contents:</b> ");
    let links: Vec<String> = sections
        .iter()
        .map(|sec| format!("<a href=\"#{}\">{}</a>", esc(&sec.id), esc(&sec.title)))
        .collect();
    s.push_str(&links.join(" · "));
    s.push_str("</nav>\n");
    for sec in sections {
        let _ = writeln!(
            s,
            "<section id=\"{}\"><h2>{}</h2>",
            esc(&sec.id),
            esc(&sec.title)
        );
        for p in &sec.paragraphs {
            let _ = writeln!(s, "<p>{}</p>", esc(p));
        }
        for f in &sec.figures {
            let _ = write!(
                s,
                "<figure id=\"{}\" class=\"plot\">{}<figcaption>{}",
                esc(&f.id),
                f.svg,
                esc(&f.caption)
            );
            if !f.data.is_empty() {
                s.push_str(" Data: ");
                let files: Vec<String> = f
                    .data
                    .iter()
                    .map(|d| format!("<a href=\"{0}\"><code>{0}</code></a>", esc(d)))
                    .collect();
                s.push_str(&files.join(", "));
                s.push('.');
            }
            s.push_str("</figcaption></figure>\n");
        }
        s.push_str(&sec.html);
        s.push_str("</section>\n");
    }
    s.push_str("</body></html>\n");
    s
}
