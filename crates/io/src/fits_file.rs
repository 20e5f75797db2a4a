//! A small safe handle over cfitsio (through `fitsio::sys`), with the operations the wlmap
//! formats need.
//!
//! Why not the high-level `fitsio` API: wlmap needs exact `f64` header values (fitsio writes 15
//! significant digits), reading every card of a header, vector (repeat > 1) table columns,
//! 4-axis images, and file names taken literally (cfitsio's `ffopen`/`ffinit` parse `!`, `[…]`
//! and `(…)` in names; `ffdkopn`/`ffdkinit` do not). Every cfitsio status is checked and turned
//! into an [`IoError`] naming the file and HDU; nothing here panics.

use crate::header::{HeaderCard, HeaderValue};
use crate::IoError;
use fitsio::sys;
use ndarray::Array3;
use std::ffi::{c_char, c_int, c_void, CString};
use std::path::{Path, PathBuf};

// cfitsio constants (fitsio.h).
pub(crate) const TBYTE: c_int = 11;
pub(crate) const TINT: c_int = 31;
pub(crate) const TUINT: c_int = 30;
pub(crate) const TLONGLONG: c_int = 81;
pub(crate) const TDOUBLE: c_int = 82;
pub(crate) const BYTE_IMG: c_int = 8;
pub(crate) const LONG_IMG: c_int = 32;
pub(crate) const ULONG_IMG: c_int = 40;
pub(crate) const DOUBLE_IMG: c_int = -64;
const LONGLONG_IMG: c_int = 64;
const IMAGE_HDU: c_int = 0;
const BINARY_TBL: c_int = 2;
const ANY_HDU: c_int = -1;
const READONLY: c_int = 0;
const CASEINSEN: c_int = 0;
const BAD_HDU_NUM: c_int = 301;
const COL_NOT_FOUND: c_int = 219;
const END_OF_FILE: c_int = 107;
const BAD_KEYCHAR: c_int = 207;
const FLEN_CARD: usize = 81;
const FLEN_KEYWORD: usize = 75;
const FLEN_VALUE: usize = 71;
const FLEN_COMMENT: usize = 73;
const FLEN_STATUS: usize = 31;

/// Kind of an HDU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HduKind {
    Image,
    Table,
}

/// One raw card as read: keyword (HIERARCH names without the prefix), parsed value, comment.
pub(crate) struct RawCard {
    pub key: String,
    pub value: HeaderValue,
    pub comment: String,
}

/// An open FITS file. Closed (and flushed, with the status checked) by [`FitsFile::close`];
/// dropping it closes it too, ignoring errors (used on error paths, where the file is deleted).
pub(crate) struct FitsFile {
    ptr: *mut sys::fitsfile,
    path: PathBuf,
    /// Label of the current HDU for messages (`primary HDU`, `extension GAMMA1`).
    hdu: String,
    /// Size of the file when opened (bytes; `u64::MAX` for files being written): no read may
    /// ask for more values than this, so a corrupt header cannot trigger a huge allocation.
    file_len: u64,
}

fn c_path(path: &Path) -> Result<CString, IoError> {
    #[cfg(unix)]
    let bytes = {
        use std::os::unix::ffi::OsStrExt;
        path.as_os_str().as_bytes().to_vec()
    };
    #[cfg(not(unix))]
    let bytes = path
        .to_str()
        .ok_or_else(|| IoError::data(path, "file name is not valid UTF-8"))?
        .as_bytes()
        .to_vec();
    CString::new(bytes).map_err(|_| IoError::data(path, "file name contains a NUL byte"))
}

fn status_text(status: c_int) -> String {
    let mut buf = [0 as c_char; FLEN_STATUS + 1];
    // SAFETY: ffgerr writes at most FLEN_STATUS (30 + NUL) characters into the buffer.
    unsafe { sys::ffgerr(status, buf.as_mut_ptr()) };
    from_c(&buf)
}

fn from_c(buf: &[c_char]) -> String {
    let bytes: Vec<u8> = buf
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

impl FitsFile {
    /// Creates a new file `tmp` (which must not exist; the name is taken literally); messages
    /// name `shown` (the final destination of an atomic write).
    pub(crate) fn create(tmp: &Path, shown: &Path) -> Result<FitsFile, IoError> {
        let path = shown;
        let name = c_path(tmp)?;
        let mut ptr = std::ptr::null_mut();
        let mut status = 0;
        // SAFETY: valid NUL-terminated name, out-pointer to a local.
        unsafe { sys::ffdkinit(&mut ptr, name.as_ptr(), &mut status) };
        let f = FitsFile {
            ptr,
            path: path.to_path_buf(),
            hdu: "file".into(),
            file_len: u64::MAX,
        };
        if status != 0 || ptr.is_null() {
            return Err(f.error(status, "creating the file"));
        }
        Ok(f)
    }

    /// Opens an existing file read-only, literally named `path`.
    pub(crate) fn open(path: &Path) -> Result<FitsFile, IoError> {
        // A clear OS message for a missing/unreadable file, before cfitsio's generic one.
        let file_len = std::fs::File::open(path)
            .and_then(|f| f.metadata())
            .map_err(|e| IoError::io(path, e))?
            .len();
        let name = c_path(path)?;
        let mut ptr = std::ptr::null_mut();
        let mut status = 0;
        // SAFETY: valid NUL-terminated name, out-pointer to a local.
        unsafe { sys::ffdkopn(&mut ptr, name.as_ptr(), READONLY, &mut status) };
        let mut f = FitsFile {
            ptr,
            path: path.to_path_buf(),
            hdu: "file".into(),
            file_len,
        };
        if status != 0 || ptr.is_null() {
            f.ptr = std::ptr::null_mut();
            return Err(f.error(status, "opening it as FITS"));
        }
        f.hdu = "primary HDU".into();
        Ok(f)
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    pub(crate) fn hdu_label(&self) -> &str {
        &self.hdu
    }

    fn error(&self, status: c_int, action: &str) -> IoError {
        IoError::Fits {
            path: self.path.clone(),
            hdu: self.hdu.clone(),
            action: action.to_string(),
            status,
            message: status_text(status),
        }
    }

    fn cstr(&self, s: &str) -> Result<CString, IoError> {
        CString::new(s).map_err(|_| IoError::data(&self.path, format!("{s:?} contains a NUL byte")))
    }

    /// Refuses to read `n` values when the file is smaller than `n` bytes (a corrupt header).
    fn check_len(&self, n: usize, what: &str) -> Result<(), IoError> {
        if n as u64 > self.file_len {
            return Err(IoError::data(
                &self.path,
                format!(
                    "{}: {what} claims {n} values but the file has only {} bytes",
                    self.hdu, self.file_len
                ),
            ));
        }
        Ok(())
    }

    fn check(&self, status: c_int, action: &str) -> Result<(), IoError> {
        if status == 0 {
            Ok(())
        } else {
            Err(self.error(status, action))
        }
    }

    /// Flushes and closes the file, reporting any error.
    pub(crate) fn close(mut self) -> Result<(), IoError> {
        let mut status = 0;
        // SAFETY: ptr is a valid open fitsfile; it is nulled so Drop does not close it again.
        unsafe { sys::ffclos(self.ptr, &mut status) };
        self.ptr = std::ptr::null_mut();
        self.check(status, "closing the file")
    }

    // ---------------------------------------------------------------- writing

    /// Appends an image HDU (the primary HDU if the file is empty) of `bitpix` with the C-order
    /// `shape` (slowest axis first; `[]` for no data) and, if given, `EXTNAME`.
    pub(crate) fn create_image(
        &mut self,
        bitpix: c_int,
        shape: &[usize],
        extname: Option<&str>,
    ) -> Result<(), IoError> {
        self.hdu = match extname {
            Some(n) => format!("extension {n}"),
            None => "primary HDU".into(),
        };
        // FITS axis order is the reverse of C order: NAXIS1 = fastest (x).
        let mut naxes: Vec<sys::LONGLONG> = shape.iter().rev().map(|&n| n as _).collect();
        let mut status = 0;
        // SAFETY: naxes has exactly naxis entries.
        unsafe {
            sys::ffcrimll(
                self.ptr,
                bitpix,
                naxes.len() as c_int,
                naxes.as_mut_ptr(),
                &mut status,
            )
        };
        self.check(status, "creating the image HDU")?;
        if let Some(n) = extname {
            self.write_card(&HeaderCard::new("EXTNAME", n, "")?)?;
        }
        Ok(())
    }

    /// Writes all pixels of the current image HDU from a C-order buffer.
    pub(crate) fn write_pixels<T: FitsPixel>(&mut self, data: &[T]) -> Result<(), IoError> {
        if data.is_empty() {
            return Ok(());
        }
        let mut status = 0;
        // SAFETY: data holds data.len() elements of the type named by T::DATATYPE; cfitsio only
        // reads from the buffer (the pointer is *mut in the C prototype only).
        unsafe {
            sys::ffppr(
                self.ptr,
                T::DATATYPE,
                1,
                data.len() as sys::LONGLONG,
                data.as_ptr() as *mut c_void,
                &mut status,
            )
        };
        self.check(status, "writing the pixels")
    }

    /// Writes one card (validated again) to the current HDU.
    pub(crate) fn write_card(&mut self, card: &HeaderCard) -> Result<(), IoError> {
        card.validate()?;
        let name = if card.is_hierarch() {
            format!("HIERARCH {}", card.key)
        } else {
            card.key.clone()
        };
        let c_name = self.cstr(&name)?;
        let mut c_value = self.cstr(&card.value.to_fits())?.into_bytes_with_nul();
        let c_comment = self.cstr(&card.comment)?;
        let mut buf = [0 as c_char; FLEN_CARD + 1];
        let mut status = 0;
        // SAFETY: ffmkky writes at most FLEN_CARD characters into `buf`; the value buffer is
        // NUL-terminated and not written to.
        unsafe {
            sys::ffmkky(
                c_name.as_ptr(),
                c_value.as_mut_ptr() as *mut c_char,
                c_comment.as_ptr(),
                buf.as_mut_ptr(),
                &mut status,
            );
        }
        self.check(status, &format!("formatting keyword {}", card.key))?;
        // SAFETY: buf is NUL-terminated card text.
        unsafe { sys::ffprec(self.ptr, buf.as_ptr(), &mut status) };
        self.check(status, &format!("writing keyword {}", card.key))
    }

    /// Writes several cards.
    pub(crate) fn write_cards<'a>(
        &mut self,
        cards: impl IntoIterator<Item = &'a HeaderCard>,
    ) -> Result<(), IoError> {
        for c in cards {
            self.write_card(c)?;
        }
        Ok(())
    }

    /// Appends a binary table with `nrows` rows and columns `(TTYPE, TFORM, TUNIT)`.
    pub(crate) fn create_table(
        &mut self,
        extname: &str,
        nrows: usize,
        columns: &[(&str, String, &str)],
    ) -> Result<(), IoError> {
        self.hdu = format!("extension {extname}");
        let owned = columns
            .iter()
            .map(|(n, f, u)| Ok([self.cstr(n)?, self.cstr(f)?, self.cstr(u)?]))
            .collect::<Result<Vec<[CString; 3]>, IoError>>()?;
        let mut ttype: Vec<*mut c_char> = owned.iter().map(|c| c[0].as_ptr() as _).collect();
        let mut tform: Vec<*mut c_char> = owned.iter().map(|c| c[1].as_ptr() as _).collect();
        let mut tunit: Vec<*mut c_char> = owned.iter().map(|c| c[2].as_ptr() as _).collect();
        let c_ext = self.cstr(extname)?;
        let mut status = 0;
        // SAFETY: the three arrays hold `columns.len()` valid C strings that outlive the call;
        // cfitsio only reads them.
        unsafe {
            sys::ffcrtb(
                self.ptr,
                BINARY_TBL,
                nrows as sys::LONGLONG,
                columns.len() as c_int,
                ttype.as_mut_ptr(),
                tform.as_mut_ptr(),
                tunit.as_mut_ptr(),
                c_ext.as_ptr(),
                &mut status,
            )
        };
        self.check(status, "creating the table")
    }

    /// Writes `data` into column `col` (1-based) starting at `row` (1-based), element 1; for a
    /// vector column of repeat r, `data.len()` must be a multiple of r (whole rows).
    pub(crate) fn write_column<T: FitsPixel>(
        &mut self,
        col: usize,
        row: usize,
        data: &[T],
    ) -> Result<(), IoError> {
        if data.is_empty() {
            return Ok(());
        }
        let mut status = 0;
        // SAFETY: data holds data.len() elements of the named type; cfitsio only reads it.
        unsafe {
            sys::ffpcl(
                self.ptr,
                T::DATATYPE,
                col as c_int,
                row as sys::LONGLONG,
                1,
                data.len() as sys::LONGLONG,
                data.as_ptr() as *mut c_void,
                &mut status,
            )
        };
        self.check(status, &format!("writing column {col}"))
    }

    /// Appends an image HDU with its cards and pixels (`data` in C order for `shape`).
    pub(crate) fn write_image<T: FitsPixel>(
        &mut self,
        extname: Option<&str>,
        shape: &[usize],
        data: &[T],
        cards: &[HeaderCard],
    ) -> Result<(), IoError> {
        // NAXIS = 0 (no data) holds no pixels, not the empty product 1.
        let n = if shape.is_empty() {
            0
        } else {
            shape.iter().product::<usize>()
        };
        if n != data.len() {
            return Err(IoError::shape(
                &self.path,
                format!(
                    "{}: {} values for shape {shape:?}",
                    extname.unwrap_or("primary HDU"),
                    data.len()
                ),
            ));
        }
        self.create_image(T::BITPIX, shape, extname)?;
        self.write_cards(cards)?;
        self.write_pixels(data)
    }

    // ---------------------------------------------------------------- reading / navigation

    /// Number of HDUs in the file.
    pub(crate) fn n_hdus(&mut self) -> Result<usize, IoError> {
        let mut n = 0;
        let mut status = 0;
        // SAFETY: valid handle, out-pointer to a local.
        unsafe { sys::ffthdu(self.ptr, &mut n, &mut status) };
        self.check(status, "counting HDUs")?;
        Ok(n.max(0) as usize)
    }

    /// Moves to HDU `index` (0 = primary).
    pub(crate) fn move_to_index(&mut self, index: usize) -> Result<HduKind, IoError> {
        let mut kind = 0;
        let mut status = 0;
        // SAFETY: valid handle, out-pointers to locals.
        unsafe { sys::ffmahd(self.ptr, index as c_int + 1, &mut kind, &mut status) };
        self.hdu = if index == 0 {
            "primary HDU".into()
        } else {
            format!("HDU {index}")
        };
        self.check(status, "moving to the HDU")?;
        if let Some(name) = self.extname()? {
            if index > 0 {
                self.hdu = format!("extension {name}");
            }
        }
        Ok(if kind == IMAGE_HDU {
            HduKind::Image
        } else {
            HduKind::Table
        })
    }

    /// Moves to the extension named `name` (case-insensitive `EXTNAME`); `Ok(None)` if absent.
    pub(crate) fn move_to_name(&mut self, name: &str) -> Result<Option<HduKind>, IoError> {
        let mut c_name = self.cstr(name)?.into_bytes_with_nul();
        let mut status = 0;
        // SAFETY: NUL-terminated name buffer; cfitsio does not write to it.
        unsafe {
            sys::ffmnhd(
                self.ptr,
                ANY_HDU,
                c_name.as_mut_ptr() as *mut c_char,
                0,
                &mut status,
            )
        };
        if status == BAD_HDU_NUM {
            return Ok(None);
        }
        self.hdu = format!("extension {name}");
        self.check(status, "moving to the extension")?;
        let mut kind = 0;
        // SAFETY: valid handle.
        unsafe { sys::ffghdt(self.ptr, &mut kind, &mut status) };
        self.check(status, "reading the HDU type")?;
        Ok(Some(if kind == IMAGE_HDU {
            HduKind::Image
        } else {
            HduKind::Table
        }))
    }

    fn extname(&mut self) -> Result<Option<String>, IoError> {
        Ok(self
            .read_cards()?
            .into_iter()
            .find(|c| c.key == "EXTNAME")
            .and_then(|c| c.value.as_str().map(str::to_string)))
    }

    /// Every keyword card of the current HDU with a value, in order (commentary cards, `END`,
    /// `CONTINUE` and complex values are skipped).
    pub(crate) fn read_cards(&mut self) -> Result<Vec<RawCard>, IoError> {
        let mut nexist = 0;
        let mut nmore = 0;
        let mut status = 0;
        // SAFETY: valid handle, out-pointers to locals.
        unsafe { sys::ffghsp(self.ptr, &mut nexist, &mut nmore, &mut status) };
        self.check(status, "reading the header size")?;
        let mut out = Vec::with_capacity(nexist.max(0) as usize);
        for i in 1..=nexist {
            let mut key = [0 as c_char; FLEN_KEYWORD + 1];
            let mut value = [0 as c_char; FLEN_VALUE + 1];
            let mut comment = [0 as c_char; FLEN_COMMENT + 1];
            // SAFETY: buffers of the sizes cfitsio documents for ffgkyn (FLEN_KEYWORD,
            // FLEN_VALUE, FLEN_COMMENT) plus one.
            unsafe {
                sys::ffgkyn(
                    self.ptr,
                    i,
                    key.as_mut_ptr(),
                    value.as_mut_ptr(),
                    comment.as_mut_ptr(),
                    &mut status,
                )
            };
            if status != 0 {
                // A non-standard key name is reported by ffgkyn but the card was read; accept
                // it (foreign files), fail on anything else.
                if status == BAD_KEYCHAR {
                    status = 0;
                } else {
                    return Err(self.error(status, &format!("reading header card {i}")));
                }
            }
            let key = from_c(&key);
            if matches!(
                key.as_str(),
                "COMMENT" | "HISTORY" | "CONTINUE" | "END" | ""
            ) {
                continue;
            }
            if let Some(v) = HeaderValue::from_fits(&from_c(&value)) {
                out.push(RawCard {
                    key,
                    value: v,
                    comment: from_c(&comment).trim_end().to_string(),
                });
            }
        }
        Ok(out)
    }

    /// C-order shape of the current image HDU (slowest axis first; empty for no data).
    pub(crate) fn image_shape(&mut self) -> Result<Vec<usize>, IoError> {
        let mut naxis = 0;
        let mut status = 0;
        // SAFETY: valid handle.
        unsafe { sys::ffgidm(self.ptr, &mut naxis, &mut status) };
        self.check(status, "reading NAXIS")?;
        let mut naxes = vec![0 as sys::LONGLONG; naxis.max(0) as usize];
        if naxis > 0 {
            // SAFETY: naxes has naxis entries.
            unsafe { sys::ffgiszll(self.ptr, naxis, naxes.as_mut_ptr(), &mut status) };
            self.check(status, "reading NAXISn")?;
        }
        Ok(naxes.iter().rev().map(|&n| n.max(0) as usize).collect())
    }

    /// Reads all `n` pixels of the current image HDU, converted by cfitsio to `T` (applying
    /// `BSCALE`/`BZERO`).
    pub(crate) fn read_pixels<T: FitsPixel>(&mut self, n: usize) -> Result<Vec<T>, IoError> {
        self.check_len(n, "the image")?;
        let mut out = vec![T::default(); n];
        if n == 0 {
            return Ok(out);
        }
        let mut anynul = 0;
        let mut status = 0;
        // SAFETY: `out` has room for n elements of the named type; null nulval = no null check.
        unsafe {
            sys::ffgpv(
                self.ptr,
                T::DATATYPE,
                1,
                n as sys::LONGLONG,
                std::ptr::null_mut(),
                out.as_mut_ptr() as *mut c_void,
                &mut anynul,
                &mut status,
            )
        };
        self.check(status, "reading the pixels")?;
        Ok(out)
    }

    /// The current image HDU as a `[plane][y][x]` cube: a 2-axis image is one plane, a 3-axis
    /// image is taken as it is, anything else is an error naming the HDU and its shape.
    pub(crate) fn read_cube<T: FitsPixel>(&mut self) -> Result<Array3<T>, IoError> {
        let shape = self.image_shape()?;
        let dims = match shape.as_slice() {
            [ny, nx] => (1, *ny, *nx),
            [nb, ny, nx] => (*nb, *ny, *nx),
            _ => {
                return Err(IoError::shape(
                    &self.path,
                    format!(
                        "{} has shape {shape:?}; expected a 2- or 3-axis image",
                        self.hdu
                    ),
                ))
            }
        };
        let data = self.read_pixels::<T>(dims.0 * dims.1 * dims.2)?;
        Array3::from_shape_vec(dims, data).map_err(|e| IoError::shape(&self.path, e.to_string()))
    }

    /// 1-based number of the column named `name` (case-insensitive), if present.
    pub(crate) fn column_number(&mut self, name: &str) -> Result<Option<usize>, IoError> {
        let mut c_name = self.cstr(name)?.into_bytes_with_nul();
        let mut col = 0;
        let mut status = 0;
        // SAFETY: NUL-terminated template buffer; out-pointer to a local.
        unsafe {
            sys::ffgcno(
                self.ptr,
                CASEINSEN,
                c_name.as_mut_ptr() as *mut c_char,
                &mut col,
                &mut status,
            )
        };
        if status == COL_NOT_FOUND {
            return Ok(None);
        }
        self.check(status, &format!("looking up column {name}"))?;
        Ok(Some(col as usize))
    }

    /// Repeat count (elements per row) of column `col`.
    pub(crate) fn column_repeat(&mut self, col: usize) -> Result<usize, IoError> {
        let mut typecode = 0;
        let mut repeat = 0;
        let mut width = 0;
        let mut status = 0;
        // SAFETY: valid handle, out-pointers to locals.
        unsafe {
            sys::ffgtclll(
                self.ptr,
                col as c_int,
                &mut typecode,
                &mut repeat,
                &mut width,
                &mut status,
            )
        };
        self.check(status, &format!("reading the type of column {col}"))?;
        Ok(repeat.max(0) as usize)
    }

    /// Number of rows of the current table.
    pub(crate) fn n_rows(&mut self) -> Result<usize, IoError> {
        let mut n = 0;
        let mut status = 0;
        // SAFETY: valid handle.
        unsafe { sys::ffgnrwll(self.ptr, &mut n, &mut status) };
        self.check(status, "reading NAXIS2 of the table")?;
        Ok(n.max(0) as usize)
    }

    /// Reads `n` elements of column `col` from row `row` (1-based), element 1, as `T`.
    pub(crate) fn read_column<T: FitsPixel>(
        &mut self,
        col: usize,
        row: usize,
        n: usize,
    ) -> Result<Vec<T>, IoError> {
        self.check_len(n, &format!("column {col}"))?;
        let mut out = vec![T::default(); n];
        if n == 0 {
            return Ok(out);
        }
        let mut anynul = 0;
        let mut status = 0;
        // SAFETY: `out` has room for n elements of the named type.
        unsafe {
            sys::ffgcv(
                self.ptr,
                T::DATATYPE,
                col as c_int,
                row as sys::LONGLONG,
                1,
                n as sys::LONGLONG,
                std::ptr::null_mut(),
                out.as_mut_ptr() as *mut c_void,
                &mut anynul,
                &mut status,
            )
        };
        if status == END_OF_FILE {
            return Err(self.error(status, &format!("reading column {col}: table too short")));
        }
        self.check(status, &format!("reading column {col}"))?;
        Ok(out)
    }
}

impl Drop for FitsFile {
    fn drop(&mut self) {
        if !self.ptr.is_null() {
            let mut status = 0;
            // SAFETY: ptr is a valid open fitsfile not yet closed.
            unsafe { sys::ffclos(self.ptr, &mut status) };
        }
    }
}

/// Element types that cfitsio converts to and from (`TDOUBLE`, `TBYTE`, …), with the `BITPIX`
/// of an image of that type. Public only so that it can bound [`crate::ArrayElement`]; it lives
/// in a private module and cannot be implemented outside this crate.
pub trait FitsPixel: Copy + Default {
    /// cfitsio datatype code.
    const DATATYPE: c_int;
    /// cfitsio image type (`BITPIX`, or cfitsio's code for the unsigned convention).
    const BITPIX: c_int;
}
impl FitsPixel for f64 {
    const DATATYPE: c_int = TDOUBLE;
    const BITPIX: c_int = DOUBLE_IMG;
}
impl FitsPixel for u8 {
    const DATATYPE: c_int = TBYTE;
    const BITPIX: c_int = BYTE_IMG;
}
impl FitsPixel for i32 {
    const DATATYPE: c_int = TINT;
    const BITPIX: c_int = LONG_IMG;
}
impl FitsPixel for u32 {
    const DATATYPE: c_int = TUINT;
    const BITPIX: c_int = ULONG_IMG;
}
impl FitsPixel for i64 {
    const DATATYPE: c_int = TLONGLONG;
    const BITPIX: c_int = LONGLONG_IMG;
}
