//! Loading a scene: TOML parsing, validation, and errors that name the file, line and
//! field.

use super::{DEFAULT_SCENE, DEFAULT_SCENE_NAME, Scene, validate};
use std::path::Path;

/// Where in a scene file an error is: a path of keys and array indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(&'static str),
    Index(usize),
}

/// Why a scene could not be loaded. Each is one line naming file, line and field.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read scene: {message}")]
    Read { file: String, message: String },
    #[error("{file}:{line}:{column}: {message}")]
    Parse { file: String, line: usize, column: usize, message: String },
    #[error("{file}:{line}: {field}: {message}")]
    Invalid { file: String, line: usize, field: String, message: String },
    /// A scene changed in code (a study's variation) that no longer validates.
    #[error("{name}: {field}: {message}")]
    Variant { name: String, field: String, message: String },
}

impl Scene {
    /// Loads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::Read { file: file.clone(), message: e.to_string() })?;
        Scene::parse(&text, &file)
    }

    /// The built-in default scene.
    pub fn builtin_default() -> Scene {
        Scene::parse(DEFAULT_SCENE, DEFAULT_SCENE_NAME).expect("the built-in default scene is valid")
    }

    /// Validates a scene built or changed in code; `name` stands for the file in
    /// messages (there is no line to name).
    pub fn validated(self, name: &str) -> Result<Scene, SceneError> {
        match validate::validate(&self) {
            Ok(()) => Ok(self),
            Err((path, message)) => {
                Err(SceneError::Variant { name: name.to_string(), field: field_name(&path), message })
            }
        }
    }

    /// Parses and validates scene text; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| {
            let offset = e.span().map_or(0, |s| s.start);
            let (line, column) = line_col(text, offset);
            let message = one_line(e.message());
            // A missing field is reported at its table, whose first key is not it.
            let message = match (message.strip_prefix("missing field `"), field_at(text, offset)) {
                (Some(rest), _) => {
                    let table = table_at(text, offset);
                    let dot = if table.is_empty() { "" } else { "." };
                    format!("{table}{dot}{}: missing; this field is required", rest.trim_end_matches('`'))
                }
                (None, Some(field)) => format!("{field}: {message}"),
                (None, None) => message,
            };
            SceneError::Parse { file: file.to_string(), line, column, message }
        })?;
        if let Err((path, message)) = validate::validate(&scene) {
            return Err(SceneError::Invalid {
                file: file.to_string(),
                line: locate(text, &path),
                field: field_name(&path),
                message,
            });
        }
        Ok(scene)
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// `fluid.ball[0].radius` for a path.
pub fn field_name(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// The dotted name of the deepest value whose text contains `offset`, so that a type
/// error ("invalid value") can name its field. None when the text does not parse.
fn field_at(text: &str, offset: usize) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    fn walk(v: &DeValue, offset: usize, name: &mut String) {
        // (name segment, where it starts: the key for tables, the item for arrays; the item)
        let children: Vec<(String, usize, &toml::Spanned<DeValue>)> = match v {
            DeValue::Table(t) => t.iter().map(|(k, v)| (format!(".{}", k.get_ref()), k.span().start, v)).collect(),
            DeValue::Array(a) => {
                a.iter().enumerate().map(|(i, v)| (format!("[{i}]"), v.span().start.saturating_sub(1), v)).collect()
            }
            _ => return,
        };
        for (seg, start, child) in children {
            if (start..=extent(child)).contains(&offset) {
                name.push_str(&seg);
                walk(child.get_ref(), offset, name);
                return;
            }
        }
    }
    let root = DeTable::parse(text).ok()?;
    let mut name = String::new();
    walk(&DeValue::Table(root.into_inner()), offset, &mut name);
    (!name.is_empty()).then(|| name.trim_start_matches('.').to_string())
}

/// The dotted name of the deepest table (header, inline or in an array of tables)
/// whose text starts at or contains `offset`; empty for the top level.
fn table_at(text: &str, offset: usize) -> String {
    use toml::de::{DeTable, DeValue};
    fn walk(v: &DeValue, offset: usize, name: &mut String) {
        let children: Vec<(String, &toml::Spanned<DeValue>)> = match v {
            DeValue::Table(t) => t.iter().map(|(k, v)| (format!(".{}", k.get_ref()), v)).collect(),
            DeValue::Array(a) => a.iter().enumerate().map(|(i, v)| (format!("[{i}]"), v)).collect(),
            _ => return,
        };
        for (seg, child) in children {
            let nested = matches!(child.get_ref(), DeValue::Table(_) | DeValue::Array(_));
            if nested && (child.span().start..=extent(child)).contains(&offset) {
                name.push_str(&seg);
                walk(child.get_ref(), offset, name);
                return;
            }
        }
    }
    let Ok(root) = DeTable::parse(text) else {
        return String::new();
    };
    let mut name = String::new();
    walk(&DeValue::Table(root.into_inner()), offset, &mut name);
    name.trim_start_matches('.').to_string()
}

/// Where a value's text ends: a table opened by a `[header]` spans only its header, so
/// its keys' values count too.
fn extent(v: &toml::Spanned<toml::de::DeValue>) -> usize {
    match v.get_ref() {
        toml::de::DeValue::Table(t) => t.values().map(extent).fold(v.span().end, usize::max),
        _ => v.span().end,
    }
}

/// The line of the deepest part of `path` present in the file (line 1 if none is).
fn locate(text: &str, path: &[Seg]) -> usize {
    use toml::de::{DeTable, DeValue};
    let Ok(root) = DeTable::parse(text) else {
        return 1;
    };
    let mut offset = None;
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut value: Option<&DeValue> = None;
    for seg in path {
        match (seg, table, value) {
            (Seg::Key(k), Some(t), _) => {
                let Some((key, v)) = t.get_key_value(*k) else {
                    break;
                };
                offset = Some(key.span().start);
                table = v.get_ref().as_table();
                value = Some(v.get_ref());
            }
            (Seg::Index(i), _, Some(v)) => {
                let Some(item) = v.as_array().and_then(|a| a.get(*i)) else {
                    break;
                };
                offset = Some(item.span().start);
                table = item.get_ref().as_table();
                value = Some(item.get_ref());
            }
            _ => break,
        }
    }
    offset.map_or(1, |o| line_col(text, o).0)
}
