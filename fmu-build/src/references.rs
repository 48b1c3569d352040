//! The documents of an FMU's `documentation/index.html` and their references to files of
//! the repository (`docs/environment.md`, `src/ode/src/lib.rs`), which a partner with only
//! the FMU does not have: a document inlined in the page becomes a link to its place in
//! the page; any other file stays its name, marked as a file of the source repository.

use std::path::Path;

use model_description::xml::escape;
use pulldown_cmark::{CowStr, Event, Tag, TagEnd};

/// One Markdown document of the page: its file name (`model-shape.md`) and its text.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub file: String,
    pub markdown: String,
}

impl Document {
    pub fn new(file: &str, markdown: &str) -> Self {
        Self { file: file.to_string(), markdown: markdown.to_string() }
    }

    /// The document at `path`.
    pub fn read(path: &Path) -> Result<Self, String> {
        let markdown = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let file = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        Ok(Self::new(file, &markdown))
    }

    /// The id of the document's place in the page.
    pub fn anchor(&self) -> String {
        anchor(&self.file)
    }
}

fn anchor(file: &str) -> String {
    format!("doc-{}", file.trim_end_matches(".md"))
}

/// The repository's top-level folders whose files the documents name.
const FOLDERS: &[&str] = &[
    "docs/",
    "src/",
    "fmu-build/",
    "presets/",
    "tests/",
    "examples/",
    "scripts/",
    "modelDescription/",
    "fuzz/",
];

/// The id of the page's note on repository files.
pub const REPOSITORY_NOTE: &str = "repository-files";

/// Where a repository path starts in `text` at byte `i`, and its length: a folder of
/// [`FOLDERS`] at the start of a word, then path characters, less a trailing `.` or `,`.
fn path_at(text: &str, i: usize) -> Option<usize> {
    let before = text[..i].chars().next_back();
    if before.is_some_and(|c| c.is_alphanumeric() || "/_.-".contains(c)) {
        return None;
    }
    let rest = &text[i..];
    FOLDERS.iter().find(|f| rest.starts_with(*f))?;
    let len = rest.find(|c: char| !(c.is_ascii_alphanumeric() || "_./-#*".contains(c))).unwrap_or(rest.len());
    let path = rest[..len].trim_end_matches(['.', ',']);
    (path.len() > path.find('/')? + 1).then_some(path.len())
}

/// The HTML of one repository path: a link to the document's place when it is inlined
/// (`inlined`: the page's file names), else the name marked as a repository file.
fn path_html(path: &str, inlined: &[String]) -> String {
    let file = path.split('#').next().unwrap_or(path);
    match file.strip_prefix("docs/").filter(|f| inlined.iter().any(|i| i == f)) {
        Some(f) => format!("<a href=\"#{}\">{}</a>", anchor(f), escape(f)),
        None => format!(
            "<span class=\"repo\" title=\"a file of the source repository (not in this FMU)\">{}</span>",
            escape(path)
        ),
    }
}

/// `text` (of a Text or Code event) with its repository paths as HTML, or `None` when it
/// names none.
fn rewrite(text: &str, inlined: &[String], code: bool) -> Option<String> {
    let mut out = String::new();
    let (mut done, mut found) = (0, false);
    let mut i = 0;
    while i < text.len() {
        if let Some(len) = text.is_char_boundary(i).then(|| path_at(text, i)).flatten() {
            out.push_str(&escape(&text[done..i]));
            out.push_str(&path_html(&text[i..i + len], inlined));
            (done, i, found) = (i + len, i + len, true);
        } else {
            i += 1;
        }
    }
    if !found {
        return None;
    }
    out.push_str(&escape(&text[done..]));
    Some(if code { format!("<code>{out}</code>") } else { out })
}

/// The events of a document with its repository paths rewritten (not inside code blocks
/// or link texts, which stay as written).
pub fn rewrite_paths<'a>(events: impl Iterator<Item = Event<'a>>, inlined: &[String]) -> Vec<Event<'a>> {
    let mut depth = 0usize;
    let mut out = Vec::new();
    for e in events {
        match &e {
            Event::Start(Tag::CodeBlock(_) | Tag::Link { .. } | Tag::Image { .. }) => depth += 1,
            Event::End(TagEnd::CodeBlock | TagEnd::Link | TagEnd::Image) => depth = depth.saturating_sub(1),
            _ => {}
        }
        let replaced = match &e {
            Event::Text(t) if depth == 0 => rewrite(t, inlined, false),
            Event::Code(t) if depth == 0 => rewrite(t, inlined, true),
            _ => None,
        };
        out.push(match replaced {
            Some(html) => Event::InlineHtml(CowStr::from(html)),
            None => e,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn html(text: &str) -> String {
        rewrite(text, &["model-shape.md".to_string()], false).unwrap_or_else(|| escape(text))
    }

    #[test]
    fn inlined_documents_are_anchors_and_other_files_are_named() {
        assert_eq!(
            html("see docs/model-shape.md, then"),
            "see <a href=\"#doc-model-shape\">model-shape.md</a>, then"
        );
        assert!(html("(docs/robustness.md).").starts_with("(<span class=\"repo\""));
        assert!(html("(docs/robustness.md).").ends_with(">docs/robustness.md</span>)."));
        assert!(html("in src/ode/src/lib.rs").contains(">src/ode/src/lib.rs</span>"));
        assert!(html("fmu-build/src/ssp.rs").contains(">fmu-build/src/ssp.rs</span>"));
        let code = rewrite("docs/model-shape.md", &["model-shape.md".to_string()], true).unwrap();
        assert_eq!(code, "<code><a href=\"#doc-model-shape\">model-shape.md</a></code>");
        // Not a path: inside a word, or a folder alone.
        assert!(!html("mysrc/x.rs").contains("span"));
        assert!(!html("docs/ alone").contains("span"));
        assert_eq!(html("a < b"), "a &lt; b");
    }
}
