//! FITS header cards: typed values, keyword validation, and the provenance keywords that every
//! wlmap output carries.
//!
//! A card is `KEY = value / comment` in 80 ASCII characters. Keys are either
//! - **standard**: 1–8 characters from `A–Z 0–9 _ -` (`PIXARCM`, `SEED`), or
//! - **long** (longer than 8 characters, or with blanks or other printable characters, but no
//!   lower-case letters: cfitsio upper-cases every keyword), written with the ESO `HIERARCH`
//!   convention that cfitsio and astropy read: `HIERARCH PARAM N_SCALES = 5 / n_scales`.
//!   astropy exposes such a card as `header['PARAM N_SCALES']` (case-insensitively).
//!   Names with lower-case letters (method parameters, diagnostics) are upper-cased in the key
//!   and kept exactly in the comment, from which [`prefixed_values`] recovers them.
//!
//! Values are written so that they read back exactly: integers as decimal integers, booleans as
//! `T`/`F`, strings quoted (one card, no `CONTINUE`), and floats with the shortest decimal
//! representation that round-trips to the same `f64` (e.g. `0.264`, `1.0E-7`), so a file
//! re-read gives bit-identical numbers. FITS headers cannot hold NaN or ±∞: such floats are
//! rejected (see [`diagnostic_value`] for how reconstructions store non-finite diagnostics).
//! Comments that do not fit on the card are truncated by cfitsio; trailing spaces of string
//! values are not significant (FITS standard 4.0, sect. 4.2.1).

use crate::fits_file::RawCard;
use crate::IoError;
use std::path::Path;

/// The value of a header card.
#[derive(Debug, Clone, PartialEq)]
pub enum HeaderValue {
    /// Integer (`SEED = 42`).
    Int(i64),
    /// Finite real (`PIXARCM = 1.0`).
    Float(f64),
    /// Character string (`METHOD = 'mrlens'`), printable ASCII.
    Str(String),
    /// Logical (`T`/`F`).
    Bool(bool),
}

impl HeaderValue {
    /// The value as an `f64` if it is numeric (`Int` or `Float`).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            HeaderValue::Int(i) => Some(*i as f64),
            HeaderValue::Float(f) => Some(*f),
            _ => None,
        }
    }

    /// The value if it is an `Int`.
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            HeaderValue::Int(i) => Some(*i),
            _ => None,
        }
    }

    /// The value if it is a `Str`.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            HeaderValue::Str(s) => Some(s),
            _ => None,
        }
    }

    /// The FITS value field: `42`, `T`, `'text    '`, `2.64E-1`-style floats.
    pub(crate) fn to_fits(&self) -> String {
        match self {
            HeaderValue::Int(i) => i.to_string(),
            HeaderValue::Bool(b) => if *b { "T" } else { "F" }.to_string(),
            HeaderValue::Float(f) => format_fits_float(*f),
            HeaderValue::Str(s) => {
                // FITS strings are quoted, quotes doubled, padded to at least 8 characters.
                let mut q = s.replace('\'', "''");
                while q.len() < 8 {
                    q.push(' ');
                }
                format!("'{q}'")
            }
        }
    }

    /// Parses a FITS value field as returned by cfitsio (`ffgkyn`); `None` for an empty field
    /// or a complex value (which wlmap never writes).
    pub(crate) fn from_fits(field: &str) -> Option<HeaderValue> {
        let t = field.trim();
        if t.is_empty() {
            return None;
        }
        if let Some(inner) = t.strip_prefix('\'') {
            let inner = inner.strip_suffix('\'').unwrap_or(inner);
            return Some(HeaderValue::Str(
                inner.replace("''", "'").trim_end().to_string(),
            ));
        }
        match t {
            "T" => return Some(HeaderValue::Bool(true)),
            "F" => return Some(HeaderValue::Bool(false)),
            _ => {}
        }
        if !t.contains(['.', 'E', 'e', 'D', 'd']) {
            if let Ok(i) = t.parse::<i64>() {
                return Some(HeaderValue::Int(i));
            }
        }
        // FITS allows a `D` exponent letter; Rust's parser is correctly rounded, so the shortest
        // round-trip representation we write comes back bit-identical.
        t.replace(['D', 'd'], "E")
            .parse::<f64>()
            .ok()
            .map(HeaderValue::Float)
    }
}

/// Shortest decimal representation that parses back to the same `f64`, in FITS form (upper-case
/// exponent letter, mantissa with a decimal point: `64.0`, `0.264`, `1.0E-7`, `-2.5E300`).
fn format_fits_float(v: f64) -> String {
    // `{:?}` is Rust's shortest round-trip representation; it switches to exponent form outside
    // [1e-4, 1e16).
    let s = format!("{v:?}");
    match s.split_once('e') {
        Some((mantissa, exp)) => {
            let mantissa = if mantissa.contains('.') {
                mantissa.to_string()
            } else {
                format!("{mantissa}.0")
            };
            format!("{mantissa}E{exp}")
        }
        None if s.contains('.') => s,
        None => format!("{s}.0"),
    }
}

impl From<i64> for HeaderValue {
    fn from(v: i64) -> Self {
        HeaderValue::Int(v)
    }
}
impl From<i32> for HeaderValue {
    fn from(v: i32) -> Self {
        HeaderValue::Int(v.into())
    }
}
impl From<f64> for HeaderValue {
    fn from(v: f64) -> Self {
        HeaderValue::Float(v)
    }
}
impl From<bool> for HeaderValue {
    fn from(v: bool) -> Self {
        HeaderValue::Bool(v)
    }
}
impl From<&str> for HeaderValue {
    fn from(v: &str) -> Self {
        HeaderValue::Str(v.to_string())
    }
}
impl From<String> for HeaderValue {
    fn from(v: String) -> Self {
        HeaderValue::Str(v)
    }
}

/// One header card. Build it with [`HeaderCard::new`], which checks that it can be written as a
/// single standard card; writers check again (the fields are public).
#[derive(Debug, Clone, PartialEq)]
pub struct HeaderCard {
    /// Keyword: standard (≤ 8 characters of `A–Z 0–9 _ -`) or long (written as `HIERARCH`).
    pub key: String,
    /// Value.
    pub value: HeaderValue,
    /// Comment (printable ASCII; may be truncated to fit the card).
    pub comment: String,
}

impl HeaderCard {
    /// A validated card: see [`HeaderCard::validate`].
    ///
    /// ```
    /// use wlmap_io::{HeaderCard, HeaderValue};
    /// let c = HeaderCard::new("SEED", 42i64, "master seed").unwrap();
    /// assert_eq!(c.value, HeaderValue::Int(42));
    /// assert!(HeaderCard::new("PARAM N_SCALES", 5i64, "").unwrap().is_hierarch());
    /// assert!(HeaderCard::new("lambda", 1.0, "").is_err()); // keys are upper case
    /// assert!(HeaderCard::new("BAD=KEY", 1i64, "").is_err());
    /// ```
    pub fn new(
        key: &str,
        value: impl Into<HeaderValue>,
        comment: &str,
    ) -> Result<HeaderCard, IoError> {
        let c = HeaderCard {
            key: key.to_string(),
            value: value.into(),
            comment: comment.to_string(),
        };
        c.validate()?;
        Ok(c)
    }

    /// Whether the key is written with the `HIERARCH` convention (not a standard 8-character
    /// keyword).
    pub fn is_hierarch(&self) -> bool {
        !is_standard_key(&self.key)
    }

    /// Checks the card: key standard or a valid long key (printable ASCII without `=` or lower-case
    /// letters, no leading or trailing blank, not itself starting with `HIERARCH`, not a
    /// commentary keyword), value
    /// finite (floats) and printable ASCII (strings), comment printable ASCII, and key + value
    /// fitting on one 80-character card.
    pub fn validate(&self) -> Result<(), IoError> {
        let bad = |reason: &str| IoError::InvalidCard {
            key: self.key.clone(),
            reason: reason.to_string(),
        };
        let k = &self.key;
        if k.is_empty() {
            return Err(bad("empty keyword"));
        }
        if !is_standard_key(k) {
            if !k.chars().all(|c| c.is_ascii_graphic() || c == ' ') {
                return Err(bad("keyword must be printable ASCII"));
            }
            if k.contains('=') {
                return Err(bad("keyword must not contain '='"));
            }
            if k.starts_with(' ') || k.ends_with(' ') {
                return Err(bad("keyword must not start or end with a blank"));
            }
            if k.bytes().any(|b| b.is_ascii_lowercase()) {
                return Err(bad(
                    "keyword must be upper case (cfitsio writes every keyword in upper case)",
                ));
            }
            if k.to_ascii_uppercase().starts_with("HIERARCH") {
                return Err(bad(
                    "give a long keyword without the HIERARCH prefix; it is added when written",
                ));
            }
        }
        if ["COMMENT", "HISTORY", "CONTINUE", "END"].contains(&k.as_str()) {
            return Err(bad("commentary and structural keywords cannot be set"));
        }
        match &self.value {
            HeaderValue::Float(f) if !f.is_finite() => {
                return Err(bad(&format!(
                    "value {f} is not finite; FITS headers hold only finite numbers"
                )))
            }
            HeaderValue::Str(s) if !s.chars().all(|c| c.is_ascii_graphic() || c == ' ') => {
                return Err(bad("string value must be printable ASCII"))
            }
            _ => {}
        }
        if !self
            .comment
            .chars()
            .all(|c| c.is_ascii_graphic() || c == ' ')
        {
            return Err(bad("comment must be printable ASCII"));
        }
        let prefix = if is_standard_key(k) {
            10 // "KEYWORD = "
        } else {
            9 + k.len() + 2 // "HIERARCH " + key + "= " (cfitsio drops the blank if needed)
        };
        let value_len = self.value.to_fits().len();
        if prefix + value_len > 80 {
            return Err(bad(&format!(
                "keyword and value need {} characters; a FITS card holds 80",
                prefix + value_len
            )));
        }
        Ok(())
    }
}

/// Whether `key` is a standard FITS keyword: 1–8 characters of `A–Z 0–9 _ -`.
pub(crate) fn is_standard_key(key: &str) -> bool {
    !key.is_empty()
        && key.len() <= 8
        && key
            .bytes()
            .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_' || b == b'-')
}

/// Keywords that describe the structure of an HDU (written by cfitsio or by the writers);
/// user headers must not contain them.
pub(crate) fn is_structural_key(key: &str) -> bool {
    const FIXED: [&str; 18] = [
        "SIMPLE", "BITPIX", "NAXIS", "EXTEND", "XTENSION", "PCOUNT", "GCOUNT", "TFIELDS",
        "EXTNAME", "EXTVER", "BSCALE", "BZERO", "BLANK", "END", "CHECKSUM", "DATASUM", "LONGSTRN",
        "THEAP",
    ];
    const INDEXED: [&str; 10] = [
        "NAXIS", "TTYPE", "TFORM", "TUNIT", "TDIM", "TNULL", "TSCAL", "TZERO", "TDISP", "TBCOL",
    ];
    if FIXED.contains(&key) {
        return true;
    }
    INDEXED.iter().any(|p| {
        key.strip_prefix(p)
            .is_some_and(|rest| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// Checks a header before it is written: every card valid, no structural keyword (`NAXIS`,
/// `EXTNAME`, …), none that the writer derives from the data (`is_owned`), no duplicate key.
pub(crate) fn check_user_header(
    path: &Path,
    header: &[HeaderCard],
    is_owned: impl Fn(&str) -> bool,
) -> Result<(), IoError> {
    for (i, c) in header.iter().enumerate() {
        c.validate()?;
        if is_structural_key(&c.key) {
            return Err(IoError::data(
                path,
                format!("header card {} describes the HDU structure and is written by cfitsio; leave it out", c.key),
            ));
        }
        if is_owned(&c.key) {
            return Err(IoError::data(
                path,
                format!(
                    "header card {} is written from the data; leave it out of the header",
                    c.key
                ),
            ));
        }
        if header[..i].iter().any(|d| d.key == c.key) {
            return Err(IoError::data(
                path,
                format!("header card {} appears twice", c.key),
            ));
        }
    }
    Ok(())
}

/// The cards of a header read from a file that are neither structural nor `is_owned`.
pub(crate) fn user_cards(raw: Vec<RawCard>, is_owned: impl Fn(&str) -> bool) -> Vec<HeaderCard> {
    raw.into_iter()
        .filter(|c| !is_structural_key(&c.key) && !is_owned(&c.key))
        .map(|c| HeaderCard {
            key: c.key,
            value: c.value,
            comment: c.comment,
        })
        .collect()
}

/// The value of `key` among raw cards, if present.
pub(crate) fn raw_value<'a>(cards: &'a [RawCard], key: &str) -> Option<&'a HeaderValue> {
    cards.iter().find(|c| c.key == key).map(|c| &c.value)
}

/// A required numeric keyword.
pub(crate) fn require_f64(
    path: &Path,
    hdu: &str,
    cards: &[RawCard],
    key: &str,
) -> Result<f64, IoError> {
    match raw_value(cards, key) {
        None => Err(IoError::keyword(path, hdu, key, "missing")),
        Some(v) => v.as_f64().ok_or_else(|| {
            IoError::keyword(path, hdu, key, format!("is {v:?}; it must be a number"))
        }),
    }
}

/// A required string keyword.
pub(crate) fn require_str(
    path: &Path,
    hdu: &str,
    cards: &[RawCard],
    key: &str,
) -> Result<String, IoError> {
    match raw_value(cards, key) {
        None => Err(IoError::keyword(path, hdu, key, "missing")),
        Some(HeaderValue::Str(s)) => Ok(s.clone()),
        Some(v) => Err(IoError::keyword(
            path,
            hdu,
            key,
            format!("is {v:?}; it must be a string"),
        )),
    }
}

/// Finds a card by key (exact match).
pub fn find_card<'a>(cards: &'a [HeaderCard], key: &str) -> Option<&'a HeaderCard> {
    cards.iter().find(|c| c.key == key)
}

/// Cards for a list of `(name, value)` pairs under a prefix, as long (`HIERARCH`) keys
/// `"<PREFIX> <NAME>"` with the exact name in the comment — e.g.
/// `parameter_cards("PARAM", &reconstructor.parameters())` gives
/// `HIERARCH PARAM N_SCALES = 5 / n_scales`. Values are typed by their text: an integer →
/// `Int`, a finite real → `Float`, `true`/`false` → `Bool`, anything else → `Str`.
///
/// ```
/// use wlmap_io::{parameter_cards, prefixed_values, HeaderValue};
/// let cards = parameter_cards("PARAM", &[("lambda".into(), "3.5".into())]).unwrap();
/// assert_eq!(cards[0].key, "PARAM LAMBDA");
/// assert_eq!(cards[0].value, HeaderValue::Float(3.5));
/// assert_eq!(prefixed_values(&cards, "PARAM"), vec![("lambda".to_string(), HeaderValue::Float(3.5))]);
/// ```
pub fn parameter_cards(
    prefix: &str,
    params: &[(String, String)],
) -> Result<Vec<HeaderCard>, IoError> {
    params
        .iter()
        .map(|(name, text)| {
            let value = if let Ok(i) = text.parse::<i64>() {
                HeaderValue::Int(i)
            } else if let Some(f) = text.parse::<f64>().ok().filter(|f| f.is_finite()) {
                HeaderValue::Float(f)
            } else if text == "true" || text == "false" {
                HeaderValue::Bool(text == "true")
            } else {
                HeaderValue::Str(text.clone())
            };
            named_card(prefix, name, value)
        })
        .collect()
}

/// The long card `"<PREFIX> <NAME>"` (upper-cased) with the exact `name` as comment.
pub(crate) fn named_card(
    prefix: &str,
    name: &str,
    value: HeaderValue,
) -> Result<HeaderCard, IoError> {
    HeaderCard::new(
        &format!("{prefix} {}", name.to_ascii_uppercase()),
        value,
        name,
    )
}

/// The name of a card written by [`named_card`] with `prefix`: the comment if it is the
/// key's name in another case (cfitsio upper-cases keys), else the key's name.
pub(crate) fn card_name(key: &str, comment: &str, prefix: &str) -> Option<String> {
    let upper = key.strip_prefix(prefix)?.strip_prefix(' ')?;
    Some(if comment.to_ascii_uppercase() == upper {
        comment.to_string()
    } else {
        upper.to_string()
    })
}

/// The `(name, value)` pairs of the cards written by [`parameter_cards`] with `prefix`, in header
/// order, with the names as given to [`parameter_cards`] (recovered from the comments).
pub fn prefixed_values(cards: &[HeaderCard], prefix: &str) -> Vec<(String, HeaderValue)> {
    cards
        .iter()
        .filter_map(|c| card_name(&c.key, &c.comment, prefix).map(|n| (n, c.value.clone())))
        .collect()
}

/// A diagnostic value as a header value: finite values as `Float`; NaN and ±∞ (which FITS
/// headers cannot hold) as the strings `'NaN'`, `'inf'`, `'-inf'`, which
/// [`diagnostic_from_value`] turns back into the same `f64`.
pub fn diagnostic_value(v: f64) -> HeaderValue {
    if v.is_finite() {
        HeaderValue::Float(v)
    } else if v.is_nan() {
        HeaderValue::Str("NaN".into())
    } else if v > 0.0 {
        HeaderValue::Str("inf".into())
    } else {
        HeaderValue::Str("-inf".into())
    }
}

/// Inverse of [`diagnostic_value`]; `None` for a value that is not a number.
pub fn diagnostic_from_value(v: &HeaderValue) -> Option<f64> {
    match v {
        HeaderValue::Str(s) => match s.as_str() {
            "NaN" => Some(f64::NAN),
            "inf" => Some(f64::INFINITY),
            "-inf" => Some(f64::NEG_INFINITY),
            _ => None,
        },
        other => other.as_f64(),
    }
}

/// The provenance keywords of the conventions (`METHOD`, `SEED`, `FIELD`, `REALIS`, `E1SIGN`,
/// `E2SIGN`, `CONFHASH`); each is written only where it applies (`Some`). `CODEVER` is added by
/// every writer unless the header already has it; `SHEARCNV` is always written by the writers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Provenance {
    /// Method name (`METHOD`), e.g. `"mrlens"`.
    pub method: Option<String>,
    /// Master seed (`SEED`). Seeds above `i64::MAX` are written as a decimal string.
    pub seed: Option<u64>,
    /// Field id (`FIELD`).
    pub field: Option<i64>,
    /// Realisation index (`REALIS`).
    pub realisation: Option<i64>,
    /// Sign applied to catalogue e1 (`E1SIGN`, ±1).
    pub e1_sign: Option<i64>,
    /// Sign applied to catalogue e2 (`E2SIGN`, ±1).
    pub e2_sign: Option<i64>,
    /// Hash of the configuration (`CONFHASH`).
    pub config_hash: Option<String>,
}

impl Provenance {
    /// The cards of the fields that are set, in a fixed order.
    pub fn cards(&self) -> Result<Vec<HeaderCard>, IoError> {
        let mut out = Vec::new();
        if let Some(m) = &self.method {
            out.push(HeaderCard::new(
                "METHOD",
                m.as_str(),
                "reconstruction method",
            )?);
        }
        if let Some(s) = self.seed {
            let v = match i64::try_from(s) {
                Ok(i) => HeaderValue::Int(i),
                Err(_) => HeaderValue::Str(s.to_string()),
            };
            out.push(HeaderCard::new("SEED", v, "master seed")?);
        }
        if let Some(f) = self.field {
            out.push(HeaderCard::new("FIELD", f, "field id")?);
        }
        if let Some(r) = self.realisation {
            out.push(HeaderCard::new("REALIS", r, "noise realisation index")?);
        }
        for (key, sign) in [("E1SIGN", self.e1_sign), ("E2SIGN", self.e2_sign)] {
            if let Some(s) = sign {
                if s != 1 && s != -1 {
                    return Err(IoError::InvalidCard {
                        key: key.into(),
                        reason: format!("sign {s} must be +1 or -1"),
                    });
                }
                out.push(HeaderCard::new(key, s, "sign applied to catalogue shear")?);
            }
        }
        if let Some(h) = &self.config_hash {
            out.push(HeaderCard::new(
                "CONFHASH",
                h.as_str(),
                "configuration hash",
            )?);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_text_round_trips_bit_identically() {
        // Seeded sweep over magnitudes and mantissas, plus edge values.
        let mut x: u64 = 0x1234_5678_9abc_def0;
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            0.264,
            0.1 + 0.2,
            1e-300,
            f64::MIN_POSITIVE,
            f64::MAX,
            -f64::MAX,
            5e-324,
            1e16,
            123456789012345680.0,
        ];
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() {
                values.push(v);
            }
        }
        for v in values {
            let text = format_fits_float(v);
            assert!(text.contains('.'), "{text} needs a decimal point");
            assert!(
                !text.contains('e'),
                "{text}: FITS uses an upper-case exponent"
            );
            let back = HeaderValue::from_fits(&text).unwrap();
            match back {
                HeaderValue::Float(b) => assert_eq!(b.to_bits(), v.to_bits(), "{text}"),
                other => panic!("{text} parsed as {other:?}"),
            }
        }
    }

    #[test]
    fn value_fields_parse_to_their_types() {
        assert_eq!(HeaderValue::from_fits("42"), Some(HeaderValue::Int(42)));
        assert_eq!(HeaderValue::from_fits(" -7 "), Some(HeaderValue::Int(-7)));
        assert_eq!(HeaderValue::from_fits("T"), Some(HeaderValue::Bool(true)));
        assert_eq!(
            HeaderValue::from_fits("1.5D2"),
            Some(HeaderValue::Float(150.0))
        );
        assert_eq!(
            HeaderValue::from_fits("'it''s   '"),
            Some(HeaderValue::Str("it's".into()))
        );
        assert_eq!(HeaderValue::from_fits(""), None);
    }

    #[test]
    fn string_values_are_quoted_and_padded() {
        assert_eq!(HeaderValue::Str("ab".into()).to_fits(), "'ab      '");
        assert_eq!(HeaderValue::Str("a'b".into()).to_fits(), "'a''b    '");
    }

    #[test]
    fn keys_are_classified_and_validated() {
        assert!(!HeaderCard::new("PIXARCM", 1.0, "").unwrap().is_hierarch());
        assert!(HeaderCard::new("TOOLONGKEY", 1.0, "")
            .unwrap()
            .is_hierarch());
        assert!(HeaderCard::new("DIAG ALPHA[2]", 1.0, "")
            .unwrap()
            .is_hierarch());
        for bad in [
            "",
            " X",
            "X ",
            "A=B",
            "HIERARCH X",
            "COMMENT",
            "é",
            "lambda",
            "PARAM x",
        ] {
            assert!(HeaderCard::new(bad, 1i64, "").is_err(), "{bad:?} accepted");
        }
        assert!(HeaderCard::new("X", f64::NAN, "").is_err());
        assert!(HeaderCard::new("X", "ünïcode", "").is_err());
        assert!(HeaderCard::new("X", "a".repeat(68).as_str(), "").is_ok());
        let e = HeaderCard::new("X", "a".repeat(69).as_str(), "").unwrap_err();
        assert!(e.to_string().contains("80"), "{e}");
    }

    #[test]
    fn structural_keys_are_recognised() {
        for k in ["NAXIS", "NAXIS3", "TTYPE12", "EXTNAME", "BITPIX"] {
            assert!(is_structural_key(k), "{k}");
        }
        for k in ["NAXISX", "PIXARCM", "TTYPE", "SEED"] {
            assert!(!is_structural_key(k), "{k}");
        }
    }

    #[test]
    fn parameter_cards_round_trip_through_prefixed_values() {
        let params = vec![
            ("n_scales".to_string(), "5".to_string()),
            ("lambda".to_string(), "3.5".to_string()),
            ("positivity".to_string(), "true".to_string()),
            ("mode".to_string(), "fdr".to_string()),
        ];
        let cards = parameter_cards("PARAM", &params).unwrap();
        let back = prefixed_values(&cards, "PARAM");
        assert_eq!(
            back,
            vec![
                ("n_scales".to_string(), HeaderValue::Int(5)),
                ("lambda".to_string(), HeaderValue::Float(3.5)),
                ("positivity".to_string(), HeaderValue::Bool(true)),
                ("mode".to_string(), HeaderValue::Str("fdr".into())),
            ]
        );
    }

    #[test]
    fn non_finite_diagnostics_survive_as_strings() {
        for v in [1.25, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(diagnostic_from_value(&diagnostic_value(v)), Some(v));
        }
        assert!(diagnostic_from_value(&diagnostic_value(f64::NAN))
            .unwrap()
            .is_nan());
    }

    #[test]
    fn provenance_rejects_signs_other_than_plus_minus_one() {
        let p = Provenance {
            e1_sign: Some(2),
            ..Default::default()
        };
        assert!(p.cards().unwrap_err().to_string().contains("E1SIGN"));
        let p = Provenance {
            seed: Some(u64::MAX),
            method: Some("ks".into()),
            ..Default::default()
        };
        let cards = p.cards().unwrap();
        assert_eq!(
            find_card(&cards, "SEED").unwrap().value,
            HeaderValue::Str(u64::MAX.to_string())
        );
    }
}
