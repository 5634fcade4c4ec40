//! Field paths into a world's raw JSON (`plant.ground.friction`,
//! `plant.ground.patches[0].friction`) and JSON merge patches.

use serde_json::Value;

/// A path that cannot be set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{path}`: {message}")]
pub struct PathError {
    /// The path as written.
    pub path: String,
    /// What is wrong, naming the first segment that failed.
    pub message: String,
}

/// One step of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// An object field.
    Key(String),
    /// An array element.
    Index(usize),
}

/// Parses `a.b[0].c` into segments.
pub fn parse_path(path: &str) -> Result<Vec<Segment>, PathError> {
    let err = |message: String| PathError {
        path: path.to_string(),
        message,
    };
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() && (out.is_empty() || rest.is_empty()) {
            return Err(err(
                "empty field name: write dot-separated fields with `[i]` indices, e.g. `plant.ground.patches[0].friction`".into(),
            ));
        }
        if key.contains(']') {
            return Err(err(format!("`{part}`: `]` without `[`")));
        }
        if !key.is_empty() {
            out.push(Segment::Key(key.to_string()));
        }
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| err(format!("`{part}`: `[` without `]`")))?;
            let i = rest[1..close]
                .parse::<usize>()
                .map_err(|_| err(format!("`{}` is not an index ≥ 0", &rest[1..close])))?;
            out.push(Segment::Index(i));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(err(format!("`{part}`: expected `.` or `[` after `]`")));
            }
        }
    }
    Ok(out)
}

fn shown(segs: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() { "the world".into() } else { s }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Sets the field at `path` to `value`.
///
/// Every segment but the last must exist (a missing field or an index past
/// the end is an error naming it); the last may add a field to an existing
/// object, since world fields are optional. Whether the new value is allowed
/// is for the world's validation to say.
pub fn set_path(root: &mut Value, path: &str, value: Value) -> Result<(), PathError> {
    let segs = parse_path(path)?;
    let err = |message: String| PathError {
        path: path.to_string(),
        message,
    };
    let mut cur = root;
    for (n, seg) in segs.iter().enumerate() {
        let last = n + 1 == segs.len();
        let here = shown(&segs[..n]);
        cur = match (seg, cur) {
            (Segment::Key(k), Value::Object(map)) => {
                if last {
                    map.insert(k.clone(), value);
                    return Ok(());
                }
                if !map.contains_key(k) {
                    {
                        let mut fields: Vec<&str> = map.keys().map(String::as_str).collect();
                        fields.sort_unstable();
                        return Err(err(format!(
                            "{} has no field `{k}` (it has: {})",
                            here,
                            fields.join(", ")
                        )));
                    }
                }
                map.get_mut(k).expect("checked above")
            }
            (Segment::Index(i), Value::Array(items)) => {
                let len = items.len();
                match items.get_mut(*i) {
                    Some(v) if last => {
                        *v = value;
                        return Ok(());
                    }
                    Some(v) => v,
                    None => {
                        return Err(err(format!(
                            "{here} has {len} element(s), so index {i} does not exist"
                        )));
                    }
                }
            }
            (Segment::Key(k), other) => {
                return Err(err(format!(
                    "{here} is {}, not an object, so it has no field `{k}`",
                    kind(other)
                )));
            }
            (Segment::Index(i), other) => {
                return Err(err(format!(
                    "{here} is {}, not an array, so it has no index {i}",
                    kind(other)
                )));
            }
        };
    }
    // an empty path cannot be parsed, so the loop always returns
    Err(err("empty path".into()))
}

/// The value at `path`, if every segment exists.
pub fn get_path<'a>(root: &'a Value, path: &str) -> Option<&'a Value> {
    let mut cur = root;
    for seg in parse_path(path).ok()? {
        cur = match seg {
            Segment::Key(k) => cur.as_object()?.get(&k)?,
            Segment::Index(i) => cur.as_array()?.get(i)?,
        };
    }
    Some(cur)
}

/// Applies a JSON merge patch (RFC 7386) to `target`: objects merge field by
/// field, `null` removes a field, anything else replaces. One addition for
/// world files, whose tagged sections (`plant`, `observer`, `controller`,
/// signals) name their kind in `type`: when a patch object names a different
/// `type` than the object it lands on, it replaces that object instead of
/// merging, so the fields of one kind never leak into another.
pub fn merge_patch(target: &mut Value, patch: &Value) {
    let Value::Object(p) = patch else {
        *target = patch.clone();
        return;
    };
    let retyped = match (target.get("type"), p.get("type")) {
        (Some(a), Some(b)) => a != b,
        _ => false,
    };
    if !target.is_object() || retyped {
        *target = Value::Object(serde_json::Map::new());
    }
    let Value::Object(t) = target else {
        return;
    };
    for (k, v) in p {
        if v.is_null() {
            t.remove(k);
        } else {
            let slot = t.entry(k.clone()).or_insert(Value::Null);
            merge_patch(slot, v);
        }
    }
}

/// The JSON text of `v` with object keys sorted at every level: the same value
/// gives the same bytes whatever order its fields were written in.
pub fn canonical_json(v: &Value) -> String {
    let mut s = String::new();
    write_canonical(v, &mut s);
    s
}

fn write_canonical(v: &Value, out: &mut String) {
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort_unstable();
            out.push('{');
            for (n, k) in keys.into_iter().enumerate() {
                if n > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(k.clone()).to_string());
                out.push(':');
                write_canonical(&map[k], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (n, x) in items.iter().enumerate() {
                if n > 0 {
                    out.push(',');
                }
                write_canonical(x, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}
