//! A scene's TOML table as Python values and back, and dotted key paths into it
//! (`lattice.tau`, `bubble[1].radius`: the form scene errors name keys in).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

/// A TOML value as the Python value of the same shape: tables as dicts, arrays as lists,
/// datetimes as their text.
pub(crate) fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => PyFloat::new(py, *f).into_any(),
        Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a dict, keys in the table's order.
pub(crate) fn table_to_py<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, to_py(py, v)?)?;
    }
    Ok(d)
}

/// A Python value as TOML, or `None` for Python's `None` (a key left out); the error names
/// `path` and what was found. Booleans, integers (also numpy's, through `__index__`), floats
/// (also numpy's, through `__float__`), strings, dicts with string keys, and lists or tuples.
pub(crate) fn from_py(obj: &Bound<'_, PyAny>, path: &str) -> Result<Option<Value>, String> {
    if obj.is_none() {
        return Ok(None);
    }
    // bool first: Python's bool is an int.
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Some(Value::Boolean(b.is_true())));
    }
    if obj.is_instance_of::<PyInt>()
        || (obj.hasattr("__index__").unwrap_or(false) && !obj.is_instance_of::<PyFloat>())
    {
        return obj
            .extract::<i64>()
            .map(|i| Some(Value::Integer(i)))
            .map_err(|_| format!("`{path}`: the integer {obj} does not fit in 64 bits"));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Some(Value::String(s.to_string())));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = Table::new();
        for (k, v) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(format!("`{path}`: a table's keys are strings, not {k}"));
            };
            let key = key.to_string();
            let sub = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            if let Some(v) = from_py(&v, &sub)? {
                t.insert(key, v);
            }
        }
        return Ok(Some(Value::Table(t)));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (k, item) in obj.try_iter().map_err(|e| e.to_string())?.enumerate() {
            let item = item.map_err(|e| e.to_string())?;
            let sub = format!("{path}[{k}]");
            match from_py(&item, &sub)? {
                Some(v) => a.push(v),
                None => return Err(format!("`{sub}`: None cannot be an entry of a list")),
            }
        }
        return Ok(Some(Value::Array(a)));
    }
    if let Ok(f) = obj.extract::<f64>() {
        return Ok(Some(Value::Float(f)));
    }
    let type_name = obj
        .get_type()
        .name()
        .map_or_else(|_| "?".to_string(), |n| n.to_string());
    Err(format!(
        "`{path}`: a value of type {type_name} has no TOML form (use a bool, int, float, str, dict or list)"
    ))
}

/// One step of a dotted key path.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// `lattice.tau` → [Key lattice, Key tau]; `bubble[1].radius` → [Key bubble, Index 1, Key radius].
fn segments(path: &str) -> Result<Vec<Segment>, String> {
    let bad = || format!("`{path}` is not a key path (like `lattice.tau` or `bubble[1].radius`)");
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() {
            return Err(bad());
        }
        out.push(Segment::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(bad)?;
            let index = rest[1..close].parse::<usize>().map_err(|_| bad())?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(bad());
            }
        }
    }
    Ok(out)
}

/// The value at `path` in `table`, or `None` where the scene does not set it.
pub(crate) fn get<'a>(table: &'a Table, path: &str) -> Result<Option<&'a Value>, String> {
    let mut here: Option<&Value> = None;
    for (k, s) in segments(path)?.iter().enumerate() {
        let next = match (k, s, here) {
            (0, Segment::Key(name), _) => table.get(name),
            (_, Segment::Key(name), Some(Value::Table(t))) => t.get(name),
            (_, Segment::Index(i), Some(Value::Array(a))) => a.get(*i),
            (_, _, Some(_)) => {
                return Err(format!(
                    "`{path}`: a part of it is neither a table nor a list"
                ));
            }
            _ => None,
        };
        match next {
            Some(v) => here = Some(v),
            None => return Ok(None),
        }
    }
    Ok(here)
}

/// Sets `path` in `table` to `value` (`None`: removes it), making the tables on the way; a
/// list index may be the list's length, which appends.
pub(crate) fn set(table: &mut Table, path: &str, value: Option<Value>) -> Result<(), String> {
    let segs = segments(path)?;
    let (last, init) = segs.split_last().expect("a path has a segment");
    let mut here = TableOrArray::Table(table);
    for (k, s) in init.iter().enumerate() {
        let next_is_index = matches!(segs[k + 1], Segment::Index(_));
        here = here.child(s, next_is_index, path)?;
    }
    here.put(last, value, path)
}

/// Where [`set`] has got to.
enum TableOrArray<'a> {
    Table(&'a mut Table),
    Array(&'a mut Vec<Value>),
}

impl<'a> TableOrArray<'a> {
    fn child(self, s: &Segment, want_array: bool, path: &str) -> Result<TableOrArray<'a>, String> {
        let empty = || {
            if want_array {
                Value::Array(Vec::new())
            } else {
                Value::Table(Table::new())
            }
        };
        let v = match (self, s) {
            (TableOrArray::Table(t), Segment::Key(name)) => {
                t.entry(name.clone()).or_insert_with(empty)
            }
            (TableOrArray::Array(a), Segment::Index(i)) => {
                let len = a.len();
                a.get_mut(*i).ok_or_else(|| {
                    format!("`{path}`: index {i} is past the list's {len} entries")
                })?
            }
            _ => {
                return Err(format!(
                    "`{path}`: a key where a list index is needed, or the reverse"
                ));
            }
        };
        match v {
            Value::Table(t) => Ok(TableOrArray::Table(t)),
            Value::Array(a) => Ok(TableOrArray::Array(a)),
            _ => Err(format!(
                "`{path}`: a part of it is neither a table nor a list"
            )),
        }
    }

    fn put(self, s: &Segment, value: Option<Value>, path: &str) -> Result<(), String> {
        match (self, s, value) {
            (TableOrArray::Table(t), Segment::Key(name), Some(v)) => {
                t.insert(name.clone(), v);
            }
            (TableOrArray::Table(t), Segment::Key(name), None) => {
                t.remove(name);
            }
            (TableOrArray::Array(a), Segment::Index(i), Some(v)) if *i == a.len() => a.push(v),
            (TableOrArray::Array(a), Segment::Index(i), Some(v)) if *i < a.len() => a[*i] = v,
            (TableOrArray::Array(a), Segment::Index(i), None) if *i < a.len() => {
                a.remove(*i);
            }
            (TableOrArray::Array(a), Segment::Index(i), _) => {
                return Err(format!(
                    "`{path}`: index {i} is past the list's {} entries",
                    a.len()
                ));
            }
            _ => {
                return Err(format!(
                    "`{path}`: a key where a list index is needed, or the reverse"
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_split_into_keys_and_indices() {
        assert_eq!(
            segments("bubble[1].radius").unwrap(),
            [
                Segment::Key("bubble".into()),
                Segment::Index(1),
                Segment::Key("radius".into())
            ]
        );
        for bad in ["", "a..b", "a[x]", "a[1", "a[1]b", ".a"] {
            assert!(segments(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn set_and_get_round_trip_through_tables_and_lists() {
        let mut t: Table = "[lattice]\ntau = 0.5001\n[[bubble]]\nx = 1.0\n"
            .parse()
            .unwrap();
        set(&mut t, "lattice.tau", Some(Value::Float(0.51))).unwrap();
        set(&mut t, "bubble[0].radius", Some(Value::Float(2.0))).unwrap();
        set(&mut t, "bubble[1]", Some(Value::Table(Table::new()))).unwrap();
        set(
            &mut t,
            "output.precision",
            Some(Value::String("f32".into())),
        )
        .unwrap();
        assert_eq!(get(&t, "lattice.tau").unwrap(), Some(&Value::Float(0.51)));
        assert_eq!(
            get(&t, "bubble[0].radius").unwrap(),
            Some(&Value::Float(2.0))
        );
        assert_eq!(get(&t, "bubble[1].x").unwrap(), None);
        assert_eq!(
            get(&t, "output.precision").unwrap().and_then(Value::as_str),
            Some("f32")
        );
        set(&mut t, "lattice.tau", None).unwrap();
        assert_eq!(get(&t, "lattice.tau").unwrap(), None);
        assert!(set(&mut t, "bubble[5].x", Some(Value::Float(1.0))).is_err());
        assert!(set(&mut t, "lattice[0]", Some(Value::Float(1.0))).is_err());
    }
}
