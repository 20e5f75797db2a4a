//! Test helpers: read back the PNGs the drawing functions wrote.

use std::path::Path;

/// The PNG signature, the first 8 bytes of every PNG file.
pub(crate) const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// Checks the signature and the IHDR chunk (which must come first) and returns the image's
/// (width, height), read big-endian from bytes 16..24.
pub(crate) fn png_dimensions(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.len() > 33,
        "{}: only {} bytes",
        path.display(),
        bytes.len()
    );
    assert_eq!(bytes[..8], SIGNATURE, "{}: not a PNG", path.display());
    assert_eq!(
        &bytes[12..16],
        b"IHDR",
        "{}: first chunk is not IHDR",
        path.display()
    );
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

/// Decodes an 8-bit RGB PNG into (width, height, rows of [r, g, b]).
pub(crate) fn decode_rgb(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// The number of distinct colours in an RGB buffer: a figure with text, axes and data has
/// many (anti-aliased text alone gives dozens); a blank one has one.
pub(crate) fn distinct_colors(rgb: &[u8]) -> usize {
    let mut set = std::collections::HashSet::new();
    for px in rgb.chunks_exact(3) {
        set.insert([px[0], px[1], px[2]]);
    }
    set.len()
}

/// Asserts that `path` is a PNG of `width × height` with drawn content (text and axes give
/// far more than 16 distinct colours through anti-aliasing; an empty canvas has one).
pub(crate) fn assert_figure(path: &Path, width: u32, height: u32) {
    assert_eq!(png_dimensions(path), (width, height), "{}", path.display());
    let (w, h, rgb) = decode_rgb(path);
    assert_eq!((w, h), (width, height));
    let n = distinct_colors(&rgb);
    assert!(
        n > 16,
        "{}: only {n} colours, nothing drawn?",
        path.display()
    );
}
