//! No silent non-finite numbers: [`check`] walks anything serialisable and names the first
//! NaN or infinity in it by its path (`section_loads[3].fz`), so that a writer refuses to put it
//! in a file. JSON would otherwise write `null` for it, and CSV `NaN`.

use serde::ser::{self, Serialize};
use std::fmt;

/// A non-finite number found at `path`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path} = {value}")]
pub struct NonFinite {
    pub path: String,
    pub value: f64,
}

impl NonFinite {
    /// The same finding with `place` (a file, a figure) in front of its path.
    pub fn within(self, place: &str) -> Self {
        Self {
            path: format!("{place}: {}", self.path),
            value: self.value,
        }
    }
}

/// `Ok` when every number in `values` is finite; the error names the first other one as
/// `what()[index]` (`what` is only called then).
pub fn check_all(
    values: impl IntoIterator<Item = f64>,
    what: impl FnOnce() -> String,
) -> Result<(), NonFinite> {
    match values.into_iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, value)) => Err(NonFinite {
            path: format!("{}[{index}]", what()),
            value,
        }),
        None => Ok(()),
    }
}

/// `Ok` when every number in `value` is finite.
pub fn check<T: Serialize + ?Sized>(value: &T) -> Result<(), NonFinite> {
    let mut checker = Checker::default();
    value.serialize(&mut checker).map_err(|e| match e {
        Stop::Found(found) => found,
        Stop::Custom(message) => NonFinite {
            path: format!("(unserialisable: {message})"),
            value: f64::NAN,
        },
    })
}

#[derive(Debug)]
enum Stop {
    Found(NonFinite),
    Custom(String),
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Found(found) => write!(f, "{found}"),
            Stop::Custom(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<T: fmt::Display>(message: T) -> Self {
        Stop::Custom(message.to_string())
    }
}

/// The path of the value being serialised, as `key.key[index]`.
#[derive(Default)]
struct Checker {
    path: String,
}

impl Checker {
    fn number(&self, value: f64) -> Result<(), Stop> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(Stop::Found(NonFinite {
                path: if self.path.is_empty() {
                    "(the value)".to_string()
                } else {
                    self.path.clone()
                },
                value,
            }))
        }
    }

    /// Serialises `value` one level down, at `segment` (`.key` or `[index]`).
    fn within<T: Serialize + ?Sized>(&mut self, segment: &str, value: &T) -> Result<(), Stop> {
        let length = self.path.len();
        if segment.starts_with('[') || self.path.is_empty() {
            self.path.push_str(segment.trim_start_matches('.'));
        } else {
            self.path.push_str(segment);
        }
        let result = value.serialize(&mut *self);
        self.path.truncate(length);
        result
    }
}

/// The compound serialisers: a sequence counts its elements, a map remembers its last key.
struct Compound<'a> {
    checker: &'a mut Checker,
    index: usize,
    key: String,
}

impl<'a> Compound<'a> {
    fn new(checker: &'a mut Checker) -> Self {
        Self {
            checker,
            index: 0,
            key: String::new(),
        }
    }

    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let segment = format!("[{}]", self.index);
        self.index += 1;
        self.checker.within(&segment, value)
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), Stop> {
        self.checker.within(&format!(".{key}"), value)
    }
}

macro_rules! accept {
    ($($name:ident: $type:ty),* $(,)?) => {
        $(fn $name(self, _: $type) -> Result<(), Stop> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Checker {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    accept!(
        serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_i128: i128, serialize_u8: u8, serialize_u16: u16,
        serialize_u32: u32, serialize_u64: u64, serialize_u128: u128, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8], serialize_unit_struct: &'static str,
    );

    fn serialize_f32(self, value: f32) -> Result<(), Stop> {
        self.number(f64::from(value))
    }

    fn serialize_f64(self, value: f64) -> Result<(), Stop> {
        self.number(value)
    }

    fn serialize_none(self) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Stop> {
        value.serialize(self)
    }

    fn serialize_unit(self) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        value.serialize(self)
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.within(&format!(".{variant}"), value)
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }

    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }

    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Stop> {
        Ok(Compound::new(self))
    }
}

/// The compound serialisers whose parts are positional (`[index]`) or named (`.key`).
macro_rules! compound {
    (positional: $($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Stop;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
                self.element(value)
            }
            fn end(self) -> Result<(), Stop> {
                Ok(())
            }
        }
    )*};
    (named: $($trait:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Stop;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), Stop> {
                self.field(key, value)
            }
            fn end(self) -> Result<(), Stop> {
                Ok(())
            }
        }
    )*};
}

compound!(positional: SerializeSeq::serialize_element, SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field, SerializeTupleVariant::serialize_field);
compound!(named: SerializeStruct, SerializeStructVariant);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        self.key = serde_json::to_value(key)
            .map(|k| match k {
                serde_json::Value::String(s) => s,
                other => other.to_string(),
            })
            .unwrap_or_default();
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let key = std::mem::take(&mut self.key);
        self.field(&key, value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::check;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Load {
        fz: f64,
        mx: f64,
    }

    #[derive(Serialize)]
    struct Trimmed {
        alpha: f64,
        loads: Vec<Load>,
        limit: Option<f64>,
    }

    #[test]
    fn names_the_first_non_finite_number_by_its_path() {
        let mut r = Trimmed {
            alpha: 0.1,
            loads: vec![Load { fz: 1.0, mx: 2.0 }, Load { fz: 3.0, mx: 4.0 }],
            limit: None,
        };
        assert_eq!(check(&r), Ok(()));
        r.loads[1].mx = f64::NAN;
        let found = check(&r).unwrap_err();
        assert_eq!(found.path, "loads[1].mx");
        assert!(found.value.is_nan());
        r.limit = Some(f64::INFINITY);
        r.loads[1].mx = 0.0;
        assert_eq!(check(&r).unwrap_err().path, "limit");
        let json = serde_json::json!({"a": [1.0, {"b": 2.0}]});
        assert_eq!(check(&json), Ok(()));
        assert_eq!(check(&[0.0, f64::NEG_INFINITY]).unwrap_err().path, "[1]");
    }
}
