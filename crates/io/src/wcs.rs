//! World-coordinate keywords of wlmap images.
//!
//! Simulated data get the linear offset WCS of the conventions: `CTYPEi = 'OFFSET'`,
//! `CUNITi = 'arcmin'`, `CRPIXi = 1`, `CRVALi = 0`, `CDELTi = θ_pix`, so that the world
//! coordinate of 0-based pixel index `i` is `i · θ_pix` arcmin (FITS pixel 1 is our pixel 0).
//! Real data carry their own `RA---TAN`/`DEC--TAN` WCS as header cards; writers then copy those
//! instead (a header is taken to carry a WCS when it has `CTYPE1`).

use crate::header::HeaderCard;
use crate::IoError;

/// The linear offset WCS for pixels of `pixel_arcmin` arcmin (axes 1 = x, 2 = y).
pub fn linear_wcs_cards(pixel_arcmin: f64) -> Result<Vec<HeaderCard>, IoError> {
    let mut out = Vec::with_capacity(10);
    for axis in 1..=2 {
        let coord = if axis == 1 { "x" } else { "y" };
        out.push(HeaderCard::new(
            &format!("CTYPE{axis}"),
            "OFFSET",
            &format!("linear offset along {coord}"),
        )?);
        out.push(HeaderCard::new(&format!("CUNIT{axis}"), "arcmin", "")?);
        out.push(HeaderCard::new(
            &format!("CRPIX{axis}"),
            1.0,
            "FITS pixel 1 = wlmap pixel 0",
        )?);
        out.push(HeaderCard::new(&format!("CRVAL{axis}"), 0.0, "")?);
        out.push(HeaderCard::new(
            &format!("CDELT{axis}"),
            pixel_arcmin,
            "pixel size (arcmin)",
        )?);
    }
    Ok(out)
}

/// Whether `key` is a celestial WCS keyword of the two image axes.
pub(crate) fn is_wcs_key(key: &str) -> bool {
    const GLOBAL: [&str; 6] = [
        "RADESYS", "EQUINOX", "LONPOLE", "LATPOLE", "WCSAXES", "RADECSYS",
    ];
    if GLOBAL.contains(&key) {
        return true;
    }
    for p in ["CTYPE", "CUNIT", "CRPIX", "CRVAL", "CDELT", "CROTA"] {
        if let Some(rest) = key.strip_prefix(p) {
            return rest == "1" || rest == "2";
        }
    }
    for p in ["CD", "PC"] {
        if let Some(rest) = key.strip_prefix(p) {
            return matches!(rest, "1_1" | "1_2" | "2_1" | "2_2");
        }
    }
    false
}

/// The WCS cards to put on an image: the user's (if the header has `CTYPE1`), else the linear
/// offset WCS for `pixel_arcmin` (if known).
pub(crate) fn image_wcs(
    header: &[HeaderCard],
    pixel_arcmin: Option<f64>,
) -> Result<Vec<HeaderCard>, IoError> {
    if header.iter().any(|c| c.key == "CTYPE1") {
        Ok(header
            .iter()
            .filter(|c| is_wcs_key(&c.key))
            .cloned()
            .collect())
    } else if let Some(p) = pixel_arcmin {
        linear_wcs_cards(p)
    } else {
        Ok(Vec::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::header::HeaderValue;

    #[test]
    fn linear_wcs_maps_pixel_index_to_index_times_pixel_size() {
        let cards = linear_wcs_cards(0.5).unwrap();
        let get = |k: &str| cards.iter().find(|c| c.key == k).unwrap().value.clone();
        // world = CRVAL + CDELT (p − CRPIX) with FITS pixel p = index + 1 → index × θ_pix.
        let (crval, cdelt, crpix) = (
            get("CRVAL1").as_f64().unwrap(),
            get("CDELT1").as_f64().unwrap(),
            get("CRPIX1").as_f64().unwrap(),
        );
        for index in [0.0, 1.0, 37.0] {
            assert_eq!(crval + cdelt * (index + 1.0 - crpix), index * 0.5);
        }
        assert_eq!(get("CTYPE2"), HeaderValue::Str("OFFSET".into()));
        assert_eq!(get("CUNIT2"), HeaderValue::Str("arcmin".into()));
    }

    #[test]
    fn wcs_keys_are_recognised() {
        for k in ["CTYPE1", "CDELT2", "CD1_2", "PC2_2", "RADESYS"] {
            assert!(is_wcs_key(k), "{k}");
        }
        for k in ["CTYPE3", "CDELT", "CD3_1", "PIXARCM"] {
            assert!(!is_wcs_key(k), "{k}");
        }
    }
}
