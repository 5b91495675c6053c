//! A report as one self-contained HTML file: styles inline, pictures as `data:` URIs, no script
//! and nothing fetched from the network, so it opens the same anywhere, offline.

use base64::Engine;
use std::fmt::Write;

/// A block of the page.
#[derive(Clone, Debug)]
pub enum Block {
    /// A heading (level 2) with an anchor id.
    Heading {
        /// The anchor.
        id: String,
        /// The text.
        text: String,
    },
    /// A paragraph of plain text.
    Text(String),
    /// Pictures side by side, each a PNG with its caption.
    Pictures(Vec<Picture>),
    /// A table: the header row, then the rows, all plain text.
    Table {
        /// The class, for tests and styles (`hypotheses`, `plan`).
        class: String,
        /// Column names.
        header: Vec<String>,
        /// Cells, row by row.
        rows: Vec<Vec<String>>,
    },
    /// Preformatted text (a plan, PDDL).
    Code(String),
}

/// A PNG and what it shows.
#[derive(Clone, Debug)]
pub struct Picture {
    /// The PNG's bytes.
    pub png: Vec<u8>,
    /// The caption (and the image's alternative text).
    pub caption: String,
}

/// A report page: a title, a one-line summary, and blocks in order.
///
/// ```
/// use apf::report::{Block, Page};
/// let page = Page {
///     title: "apf estimate".into(),
///     summary: "p = 0.93".into(),
///     blocks: vec![Block::Text("one & two".into())],
/// };
/// let html = page.to_html();
/// assert!(html.starts_with("<!DOCTYPE html>") && html.contains("one &amp; two"));
/// assert!(!html.contains("http://") && !html.contains("https://"));
/// ```
#[derive(Clone, Debug)]
pub struct Page {
    /// The page's title.
    pub title: String,
    /// One line under the title.
    pub summary: String,
    /// The content.
    pub blocks: Vec<Block>,
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1400px;color:#222;padding:0 1em}\
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
.summary{color:#555}figure{display:inline-block;margin:.4em 1em .4em 0;vertical-align:top;max-width:48%}figure:only-child{max-width:100%}\
figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.9em;color:#444}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
th{background:#f0f0f0}pre{background:#f6f6f6;padding:.6em;overflow-x:auto}";

impl Page {
    /// The page as HTML text.
    pub fn to_html(&self) -> String {
        let mut html = String::new();
        let _ = write!(
            html,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n<p class=\"summary\">{}</p>\n",
            escape(&self.title),
            escape(&self.title),
            escape(&self.summary)
        );
        for block in &self.blocks {
            block.write(&mut html);
        }
        html.push_str("</body>\n</html>\n");
        html
    }
}

impl Block {
    fn write(&self, html: &mut String) {
        match self {
            Block::Heading { id, text } => {
                let _ = writeln!(html, "<h2 id=\"{}\">{}</h2>", escape(id), escape(text));
            }
            Block::Text(text) => {
                let _ = writeln!(html, "<p>{}</p>", escape(text));
            }
            Block::Pictures(pictures) => {
                html.push_str("<div class=\"pictures\">\n");
                for picture in pictures {
                    let _ = writeln!(
                        html,
                        "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>",
                        escape(&picture.caption),
                        base64::engine::general_purpose::STANDARD.encode(&picture.png),
                        escape(&picture.caption)
                    );
                }
                html.push_str("</div>\n");
            }
            Block::Table {
                class,
                header,
                rows,
            } => {
                let _ = write!(html, "<table class=\"{}\"><tr>", escape(class));
                for cell in header {
                    let _ = write!(html, "<th>{}</th>", escape(cell));
                }
                html.push_str("</tr>\n");
                for row in rows {
                    html.push_str("<tr>");
                    for cell in row {
                        let _ = write!(html, "<td>{}</td>", escape(cell));
                    }
                    html.push_str("</tr>\n");
                }
                html.push_str("</table>\n");
            }
            Block::Code(text) => {
                let _ = writeln!(html, "<pre>{}</pre>", escape(text));
            }
        }
    }
}

/// Text made safe for HTML content and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_in_text_is_escaped() {
        let page = Page {
            title: "<script>".into(),
            summary: String::new(),
            blocks: vec![Block::Table {
                class: "plan".into(),
                header: vec!["a\"b".into()],
                rows: vec![vec!["(pick x)".into()]],
            }],
        };
        let html = page.to_html();
        assert!(!html.contains("<script>"), "{html}");
        assert!(html.contains("a&quot;b"), "{html}");
    }
}
