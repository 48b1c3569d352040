//! `fmuResourceLocation` -> a local directory.
//!
//! What importers send, seen in testing (docs/requirements.md section 5): `file:///path/resources`, the same
//! with a trailing slash, `file:////path` (four slashes), `file://localhost/path`,
//! `file:/path`, percent-encoded characters (`%20` for a space), and on Windows
//! `file:///C:/path`. Anything else (NULL, another scheme, a remote host) gives `None`:
//! the model decides whether it can live without its resources.

use std::path::{Path, PathBuf};

/// Turn a resource-location URI into a local path, or `None` if it is not a local file URI.
///
/// A bare absolute path (no scheme) is also accepted, as a few importers send one.
pub fn resource_path(uri: &str) -> Option<PathBuf> {
    let uri = uri.trim();
    let rest = match uri.get(..5) {
        Some(s) if s.eq_ignore_ascii_case("file:") => &uri[5..],
        _ => {
            // A bare absolute path, not a URI.
            return if uri.starts_with('/') && !uri.starts_with("//") {
                Some(strip_trailing_slash(percent_decode(uri)?).into())
            } else {
                None
            };
        }
    };
    // Authority: "file://host/path". "file:///p" has an empty host, "file:////p" has
    // extra slashes (treated as an empty host too), "file:/p" has none.
    let path = if let Some(after) = rest.strip_prefix("//") {
        if after.starts_with('/') {
            after.trim_start_matches('/')
        } else {
            let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
            if !host.eq_ignore_ascii_case("localhost") {
                return None;
            }
            path.trim_start_matches('/')
        }
    } else if rest.starts_with('/') {
        rest.trim_start_matches('/')
    } else {
        return None;
    };
    // A query or fragment has no meaning for a directory.
    let path = &path[..path.find(['?', '#']).unwrap_or(path.len())];
    let decoded = percent_decode(path)?;
    let decoded = strip_trailing_slash(decoded);
    Some(absolute(decoded).into())
}

#[cfg(windows)]
fn absolute(p: String) -> String {
    // "C:/dir" stays a drive path; anything else is made root-relative.
    let b = p.as_bytes();
    if b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':' {
        p
    } else {
        format!("/{p}")
    }
}

#[cfg(not(windows))]
fn absolute(p: String) -> String {
    format!("/{p}")
}

fn strip_trailing_slash(mut p: String) -> String {
    while p.len() > 1 && p.ends_with('/') {
        p.pop();
    }
    p
}

/// Decode `%XX` escapes. A `%` not followed by two hex digits is kept literally (importers
/// do not always encode a `%` in a path); bytes that do not form UTF-8 give `None`.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push(h << 4 | l);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8(out).ok()
}

fn hex(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'a'..=b'f' => Some(c - b'a' + 10),
        b'A'..=b'F' => Some(c - b'A' + 10),
        _ => None,
    }
}

/// The file `name` of the FMU's resources directory, parsed by `parse`, or `None` when
/// there is no such directory or file. Errors name the file (`what` says what it is).
pub fn read_resource<T>(
    resources: Option<&Path>,
    name: &str,
    what: &str,
    parse: impl FnOnce(&[u8]) -> Result<T, String>,
) -> Result<Option<T>, String> {
    let Some(file) = resources.map(|r| r.join(name)).filter(|f| f.is_file()) else {
        return Ok(None);
    };
    let bytes =
        std::fs::read(&file).map_err(|e| format!("cannot read the {what} {}: {e}", file.display()))?;
    parse(&bytes).map(Some).map_err(|e| format!("{}: {e}", file.display()))
}

/// A text resource's bytes as UTF-8, for [`read_resource`]'s parsers of text.
pub fn utf8(bytes: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))
}

#[cfg(all(test, not(windows)))]
mod tests {
    use super::resource_path;
    use std::path::PathBuf;

    fn p(s: &str) -> Option<PathBuf> {
        Some(PathBuf::from(s))
    }

    #[test]
    fn importer_variants() {
        assert_eq!(resource_path("file:///tmp/fmu/resources"), p("/tmp/fmu/resources"));
        assert_eq!(resource_path("file:///tmp/fmu/resources/"), p("/tmp/fmu/resources"));
        assert_eq!(resource_path("file:////tmp/fmu/resources"), p("/tmp/fmu/resources"));
        assert_eq!(resource_path("file://localhost/tmp/r"), p("/tmp/r"));
        assert_eq!(resource_path("FILE://LOCALHOST/tmp/r/"), p("/tmp/r"));
        assert_eq!(resource_path("file:/tmp/r"), p("/tmp/r"));
        assert_eq!(resource_path("file:///tmp/my%20fmu/resources"), p("/tmp/my fmu/resources"));
        assert_eq!(resource_path("file:///tmp/a%2Fb%c3%a9"), p("/tmp/a/bé"));
        assert_eq!(resource_path("file:///tmp/100%/x"), p("/tmp/100%/x"));
        assert_eq!(resource_path("file:///tmp/x%4"), p("/tmp/x%4"));
        assert_eq!(resource_path("file:///"), p("/"));
        assert_eq!(resource_path("/tmp/plain path"), p("/tmp/plain path"));
    }

    #[test]
    fn not_local() {
        assert_eq!(resource_path("http://example.com/r"), None);
        assert_eq!(resource_path("file://server/share/r"), None);
        assert_eq!(resource_path("relative/dir"), None);
        assert_eq!(resource_path(""), None);
        assert_eq!(resource_path("file:relative"), None);
        assert_eq!(resource_path("file:///tmp/%ff%fe"), None); // not UTF-8
    }
}
