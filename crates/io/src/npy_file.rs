//! NumPy `.npy` files: the header of format versions 1.0, 2.0 and 3.0, and the numeric and
//! boolean element types wlmap exchanges (maps, cubes, label images).
//!
//! A `.npy` file is the magic string `\x93NUMPY`, a major and minor version byte, the header
//! length (little-endian `u16` in version 1, `u32` in versions 2 and 3), a Python dictionary
//! literal such as `{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }` padded with
//! spaces and ended by `\n`, then the raw elements (C order unless `fortran_order`). This module
//! reads every element type of [`NpyDtype`] in either byte order and either memory order, and
//! writes little-endian C-order files of version 1.0 with the header padded to 64 bytes (what
//! `numpy.save` writes). Other element types (complex, strings, records, objects) are refused
//! with an error naming the descriptor.

use crate::IoError;
use ndarray::{ArrayD, ArrayViewD, IxDyn, ShapeBuilder};
use std::io::Write;
use std::path::Path;

const MAGIC: &[u8; 6] = b"\x93NUMPY";

/// The element types wlmap reads from `.npy` files (numpy kind and size).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NpyDtype {
    /// `b1`: one byte, 0 or 1.
    Bool,
    /// `u1`.
    U8,
    /// `u2`.
    U16,
    /// `u4`.
    U32,
    /// `i2`.
    I16,
    /// `i4`.
    I32,
    /// `i8`.
    I64,
    /// `f4`.
    F32,
    /// `f8`.
    F64,
}

impl NpyDtype {
    /// Bytes per element.
    fn size(self) -> usize {
        match self {
            NpyDtype::Bool | NpyDtype::U8 => 1,
            NpyDtype::U16 | NpyDtype::I16 => 2,
            NpyDtype::U32 | NpyDtype::I32 | NpyDtype::F32 => 4,
            NpyDtype::I64 | NpyDtype::F64 => 8,
        }
    }

    /// The type of a numpy kind-and-size code (`f8`, `i4`, `b1`, …).
    fn from_code(code: &str) -> Option<NpyDtype> {
        Some(match code {
            "b1" => NpyDtype::Bool,
            "u1" => NpyDtype::U8,
            "u2" => NpyDtype::U16,
            "u4" => NpyDtype::U32,
            "i2" => NpyDtype::I16,
            "i4" => NpyDtype::I32,
            "i8" => NpyDtype::I64,
            "f4" => NpyDtype::F32,
            "f8" => NpyDtype::F64,
            _ => return None,
        })
    }

    /// One element (`bytes.len() == self.size()`) as `f64`; exact for every type but `i64`
    /// beyond ±2⁵³.
    fn to_f64(self, bytes: &[u8], big_endian: bool) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let b = bytes.try_into().expect("element size");
                if big_endian {
                    <$t>::from_be_bytes(b) as f64
                } else {
                    <$t>::from_le_bytes(b) as f64
                }
            }};
        }
        match self {
            NpyDtype::Bool | NpyDtype::U8 => f64::from(bytes[0]),
            NpyDtype::U16 => num!(u16),
            NpyDtype::U32 => num!(u32),
            NpyDtype::I16 => num!(i16),
            NpyDtype::I32 => num!(i32),
            NpyDtype::I64 => num!(i64),
            NpyDtype::F32 => num!(f32),
            NpyDtype::F64 => num!(f64),
        }
    }
}

/// What the header of a `.npy` file says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NpyHeader {
    /// Element type.
    pub dtype: NpyDtype,
    /// Whether multi-byte elements are big-endian (`>` in the descriptor).
    pub big_endian: bool,
    /// Whether the elements are stored in Fortran (column-major) order.
    pub fortran_order: bool,
    /// Logical shape (C axis order).
    pub shape: Vec<usize>,
}

/// Element types [`write_npy`] can write, little-endian.
pub trait NpyElement: Copy {
    /// The numpy descriptor (`'<f8'`, `'|b1'`, …).
    const DESCR: &'static str;
    /// Appends the element's little-endian bytes to `out`.
    fn put(self, out: &mut Vec<u8>);
}

macro_rules! npy_element {
    ($t:ty, $descr:literal) => {
        impl NpyElement for $t {
            const DESCR: &'static str = $descr;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    };
}
npy_element!(f64, "<f8");
npy_element!(f32, "<f4");
npy_element!(i64, "<i8");
npy_element!(i32, "<i4");
npy_element!(i16, "<i2");
npy_element!(u32, "<u4");
npy_element!(u16, "<u2");
npy_element!(u8, "|u1");

impl NpyElement for bool {
    const DESCR: &'static str = "|b1";
    fn put(self, out: &mut Vec<u8>) {
        out.push(u8::from(self));
    }
}

/// Parses the preamble and header of a `.npy` file held in `bytes`; returns the header and
/// the offset of the first element. The message of an error says what is wrong.
pub fn parse_npy_header(bytes: &[u8]) -> Result<(NpyHeader, usize), String> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err("not a .npy file (the magic string \\x93NUMPY is missing)".into());
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (len, start) = match major {
        1 => (
            usize::from(u16::from_le_bytes([bytes[8], bytes[9]])),
            10usize,
        ),
        2 | 3 if bytes.len() >= 12 => {
            let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (usize::try_from(n).unwrap_or(usize::MAX), 12)
        }
        _ => {
            return Err(format!(
                "unsupported .npy format version {major}.{minor} (supported: 1.0, 2.0, 3.0)"
            ))
        }
    };
    let end = start
        .checked_add(len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| {
            format!(
                "the header announces {len} bytes but the file has only {}",
                bytes.len()
            )
        })?;
    let text = std::str::from_utf8(&bytes[start..end])
        .map_err(|_| "the header is not valid text".to_string())?;
    Ok((parse_header_dict(text)?, end))
}

/// A value of the header dictionary.
#[derive(Debug, PartialEq)]
enum Literal {
    Str(String),
    Bool(bool),
    Tuple(Vec<usize>),
}

/// Parses `{'descr': …, 'fortran_order': …, 'shape': (…), }` (keys in any order, each once).
fn parse_header_dict(text: &str) -> Result<NpyHeader, String> {
    let bad = |what: &str| format!("malformed header {:?}: {what}", text.trim_end());
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
    };
    p.expect(b'{').map_err(|_| bad("expected '{'"))?;
    let (mut descr, mut fortran, mut shape) = (None, None, None);
    loop {
        p.skip_space();
        if p.eat(b'}') {
            break;
        }
        let key = match p.literal().map_err(|e| bad(&e))? {
            Literal::Str(k) => k,
            _ => return Err(bad("a key must be a string")),
        };
        p.expect(b':')
            .map_err(|_| bad("expected ':' after a key"))?;
        let value = p.literal().map_err(|e| bad(&e))?;
        let slot_taken = match (key.as_str(), value) {
            ("descr", Literal::Str(d)) => descr.replace(d).is_some(),
            ("fortran_order", Literal::Bool(f)) => fortran.replace(f).is_some(),
            ("shape", Literal::Tuple(s)) => shape.replace(s).is_some(),
            ("descr" | "fortran_order" | "shape", _) => {
                return Err(bad(&format!("key '{key}' has a value of the wrong type")))
            }
            _ => return Err(bad(&format!("unknown key '{key}'"))),
        };
        if slot_taken {
            return Err(bad(&format!("key '{key}' appears twice")));
        }
        p.skip_space();
        if !p.eat(b',') {
            p.expect(b'}').map_err(|_| bad("expected ',' or '}'"))?;
            break;
        }
    }
    p.skip_space();
    if p.i != p.s.len() {
        return Err(bad("text after the closing '}'"));
    }
    let descr = descr.ok_or_else(|| bad("key 'descr' missing"))?;
    let fortran_order = fortran.ok_or_else(|| bad("key 'fortran_order' missing"))?;
    let shape = shape.ok_or_else(|| bad("key 'shape' missing"))?;
    let (order, code) = descr.split_at(descr.len().min(1));
    let big_endian = match order {
        "<" | "|" => false,
        ">" => true,
        "=" => cfg!(target_endian = "big"),
        _ => return Err(format!("unsupported element type '{descr}'")),
    };
    let dtype = NpyDtype::from_code(code).ok_or_else(|| {
        format!(
            "unsupported element type '{descr}'; supported element types are f64, f32, i64, \
             i32, i16, u32, u16, u8, bool"
        )
    })?;
    Ok(NpyHeader {
        dtype,
        big_endian,
        fortran_order,
        shape,
    })
}

/// A cursor over the header text.
struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn skip_space(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn eat(&mut self, c: u8) -> bool {
        self.skip_space();
        if self.s.get(self.i) == Some(&c) {
            self.i += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: u8) -> Result<(), ()> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(())
        }
    }

    /// A quoted string, `True`/`False` or a tuple of non-negative integers.
    fn literal(&mut self) -> Result<Literal, String> {
        self.skip_space();
        match self.s.get(self.i) {
            Some(&q @ (b'\'' | b'"')) => {
                let from = self.i + 1;
                let len = self.s[from..]
                    .iter()
                    .position(|&c| c == q)
                    .ok_or("unterminated string")?;
                self.i = from + len + 1;
                let text = std::str::from_utf8(&self.s[from..from + len])
                    .map_err(|_| "a string is not valid text")?;
                Ok(Literal::Str(text.to_string()))
            }
            Some(b'(') => {
                self.i += 1;
                let mut dims = Vec::new();
                loop {
                    if self.eat(b')') {
                        break;
                    }
                    let from = self.i;
                    while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                        self.i += 1;
                    }
                    let digits = std::str::from_utf8(&self.s[from..self.i]).unwrap_or("");
                    let d = digits
                        .parse::<usize>()
                        .map_err(|_| "a shape entry is not a non-negative integer")?;
                    dims.push(d);
                    if !self.eat(b',') {
                        self.expect(b')')
                            .map_err(|_| "expected ',' or ')' in the shape")?;
                        break;
                    }
                }
                Ok(Literal::Tuple(dims))
            }
            _ => {
                for (word, v) in [("True", true), ("False", false)] {
                    if self.s[self.i..].starts_with(word.as_bytes()) {
                        self.i += word.len();
                        return Ok(Literal::Bool(v));
                    }
                }
                Err("expected a string, True, False or a tuple".into())
            }
        }
    }
}

/// Reads a `.npy` file as `f64` elements in its logical (C-order) shape, whatever its element
/// type of [`NpyDtype`], byte order and memory order. The file must hold exactly the elements
/// its header announces (a shorter or longer file is an error, checked before allocating).
pub fn read_npy(path: &Path) -> Result<ArrayD<f64>, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::io(path, e))?;
    let fail = |message: String| IoError::Npy {
        path: path.to_path_buf(),
        message,
    };
    let (header, offset) = parse_npy_header(&bytes).map_err(fail)?;
    let n = header
        .shape
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| fail(format!("shape {:?} overflows", header.shape)))?;
    let data = &bytes[offset..];
    let size = header.dtype.size();
    if n.checked_mul(size) != Some(data.len()) {
        return Err(fail(format!(
            "header announces {n} elements of {size} bytes (shape {:?}) but the file holds {} \
             data bytes",
            header.shape,
            data.len()
        )));
    }
    let values: Vec<f64> = data
        .chunks_exact(size)
        .map(|b| header.dtype.to_f64(b, header.big_endian))
        .collect();
    let shape = IxDyn(&header.shape);
    let array = if header.fortran_order {
        ArrayD::from_shape_vec(shape.f(), values)
    } else {
        ArrayD::from_shape_vec(shape, values)
    }
    .map_err(|e| fail(e.to_string()))?;
    Ok(array.as_standard_layout().into_owned())
}

/// Writes `a` as a little-endian, C-order `.npy` file of format version 1.0 to `w`. Callers
/// that write to a path use [`crate::write_array`], which is atomic.
pub fn write_npy<T: NpyElement, W: Write>(mut w: W, a: ArrayViewD<'_, T>) -> std::io::Result<()> {
    let dims: Vec<String> = a.shape().iter().map(usize::to_string).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {shape}, }}",
        T::DESCR
    );
    // Pad with spaces so that magic + version + length + header (ending in '\n') is a
    // multiple of 64 bytes, as numpy does.
    let total = MAGIC.len() + 4 + header.len() + 1;
    header.push_str(&" ".repeat((64 - total % 64) % 64));
    header.push('\n');
    let len = u16::try_from(header.len()).map_err(|_| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "npy header too long")
    })?;
    let mut out = Vec::with_capacity(header.len() + 10 + a.len() * 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for &v in a.iter() {
        v.put(&mut out);
    }
    w.write_all(&out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array1, Array2, Array3};

    fn to_bytes<T: NpyElement>(a: ArrayViewD<'_, T>) -> Vec<u8> {
        let mut out = Vec::new();
        write_npy(&mut out, a).unwrap();
        out
    }

    fn read_bytes(dir: &Path, bytes: &[u8]) -> Result<ArrayD<f64>, IoError> {
        let path = dir.join("a.npy");
        std::fs::write(&path, bytes).unwrap();
        read_npy(&path)
    }

    #[test]
    fn every_element_type_round_trips_through_f64() {
        let dir = tempfile::tempdir().unwrap();
        let f = Array3::from_shape_fn((2, 3, 4), |(p, y, x)| (p * 12 + y * 4 + x) as f64 - 7.5);
        macro_rules! check {
            ($t:ty, $conv:expr) => {{
                let a = f.mapv($conv).into_dyn();
                let back = read_bytes(dir.path(), &to_bytes(a.view())).unwrap();
                let want = f.mapv(|v| $conv(v) as f64).into_dyn();
                assert_eq!(back, want, "{}", <$t as NpyElement>::DESCR);
            }};
        }
        check!(f64, |v: f64| v);
        check!(f32, |v: f64| v as f32);
        check!(i64, |v: f64| v as i64);
        check!(i32, |v: f64| v as i32);
        check!(i16, |v: f64| v as i16);
        check!(u32, |v: f64| v.abs() as u32);
        check!(u16, |v: f64| v.abs() as u16);
        check!(u8, |v: f64| v.abs() as u8);
        let b = f.mapv(|v| v > 0.0).into_dyn();
        let back = read_bytes(dir.path(), &to_bytes(b.view())).unwrap();
        assert_eq!(back, b.mapv(|v| f64::from(u8::from(v))));
    }

    #[test]
    fn written_files_follow_the_numpy_layout() {
        let a = Array2::<f64>::zeros((3, 4)).into_dyn();
        let bytes = to_bytes(a.view());
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
        assert_eq!((10 + len) % 64, 0);
        let text = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(
            text.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }"),
            "{text}"
        );
        assert!(text.ends_with('\n'));
        assert_eq!(bytes.len(), 10 + len + 12 * 8);
        let v = Array1::<i32>::zeros(5).into_dyn();
        let bytes = to_bytes(v.view());
        assert!(String::from_utf8_lossy(&bytes).contains("'shape': (5,)"));
    }

    /// A version-1.0 file with the given header dictionary and data bytes.
    fn raw(dict: &str, data: &[u8]) -> Vec<u8> {
        let mut h = dict.to_string();
        h.push('\n');
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&[1, 0]);
        out.extend_from_slice(&(h.len() as u16).to_le_bytes());
        out.extend_from_slice(h.as_bytes());
        out.extend_from_slice(data);
        out
    }

    #[test]
    fn fortran_order_and_big_endian_files_are_read_in_logical_order() {
        let dir = tempfile::tempdir().unwrap();
        // Logical 2 × 3 array v[r][c] = 10 r + c, stored column by column, big-endian i32.
        let mut data = Vec::new();
        for c in 0..3i32 {
            for r in 0..2i32 {
                data.extend_from_slice(&(10 * r + c).to_be_bytes());
            }
        }
        let bytes = raw(
            "{'descr': '>i4', 'fortran_order': True, 'shape': (2, 3), }",
            &data,
        );
        let a = read_bytes(dir.path(), &bytes).unwrap();
        let want = Array2::from_shape_fn((2, 3), |(r, c)| (10 * r + c) as f64).into_dyn();
        assert_eq!(a, want);
        // Keys in another order, double quotes, no trailing comma, version 2.0 length field.
        let h = "{\"shape\": (2,), \"descr\": \"<f8\", \"fortran_order\": False}\n";
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&[2, 0]);
        bytes.extend_from_slice(&(h.len() as u32).to_le_bytes());
        bytes.extend_from_slice(h.as_bytes());
        bytes.extend_from_slice(&1.5f64.to_le_bytes());
        bytes.extend_from_slice(&(-2.0f64).to_le_bytes());
        let a = read_bytes(dir.path(), &bytes).unwrap();
        assert_eq!(a.into_raw_vec_and_offset().0, vec![1.5, -2.0]);
    }

    #[test]
    fn unsupported_or_corrupt_files_are_clear_errors() {
        let dir = tempfile::tempdir().unwrap();
        let err = |bytes: &[u8]| read_bytes(dir.path(), bytes).unwrap_err().to_string();
        let e = err(&raw(
            "{'descr': '<c16', 'fortran_order': False, 'shape': (1,), }",
            &[0; 16],
        ));
        assert!(e.contains("unsupported element type '<c16'"), "{e}");
        assert!(e.contains("a.npy"), "{e}");
        let e = err(&raw(
            "{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (1,), }",
            &[0; 8],
        ));
        assert!(e.contains("malformed header"), "{e}");
        let e = err(&raw("{'descr': '<f8', 'shape': (1,), }", &[0; 8]));
        assert!(e.contains("'fortran_order' missing"), "{e}");
        let e = err(&raw(
            "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }",
            &[0; 40],
        ));
        assert!(
            e.contains("6 elements of 8 bytes") && e.contains("40 data bytes"),
            "{e}"
        );
        let e = err(b"\x93NUMPY\x04\x00\x10\x00");
        assert!(e.contains("version 4.0"), "{e}");
        let e = err(b"PK\x03\x04 a zip file, not npy");
        assert!(e.contains("magic"), "{e}");
        let e = err(b"\x93NUMPY\x01\x00\xff\x00{'descr'");
        assert!(e.contains("announces 255 bytes"), "{e}");
    }
}
