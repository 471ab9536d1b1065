//! A ZIP writer for FMUs: stored (uncompressed) entries, the method every ZIP reader and the
//! FMI standard accept, with fixed timestamps so that the same files give the same archive
//! byte for byte. Written here rather than taken from a crate: the whole format needed is a
//! hundred lines, and it keeps the FMU crate free of dependencies.

/// Largest entry or archive size this writer supports \[bytes\] (no ZIP64).
pub const MAX_SIZE: usize = u32::MAX as usize - 1;

/// Why an archive could not be written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArchiveError {
    /// An entry or the whole archive is beyond [`MAX_SIZE`].
    #[error("{0} is larger than the 4 GiB a ZIP without ZIP64 can hold")]
    TooLarge(String),
    /// An entry name that is empty, absolute, has a backslash or a `..` part, or repeats.
    #[error("bad entry name `{0}`")]
    BadName(String),
}

/// The ZIP archive of `entries` (path inside the archive, contents), in the order given.
pub fn zip(entries: &[(String, Vec<u8>)]) -> Result<Vec<u8>, ArchiveError> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (i, (name, data)) in entries.iter().enumerate() {
        check_name(name, &entries[..i])?;
        if data.len() > MAX_SIZE {
            return Err(ArchiveError::TooLarge(name.clone()));
        }
        let offset = out.len();
        let crc = crc32(data);
        let size = data.len() as u32;
        // Local file header.
        put32(&mut out, 0x0403_4b50);
        header_fields(&mut out, crc, size, name);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        // Central directory record.
        put32(&mut central, 0x0201_4b50);
        put16(&mut central, 0x0314); // made by: Unix, ZIP 2.0
        header_fields(&mut central, crc, size, name);
        put16(&mut central, 0); // comment length
        put16(&mut central, 0); // disk number
        put16(&mut central, 0); // internal attributes
        put32(&mut central, 0o100644 << 16); // external: a regular file, rw-r--r--
        put32(&mut central, offset_u32(offset, name)?);
        central.extend_from_slice(name.as_bytes());
    }
    let central_offset = offset_u32(out.len(), "the central directory")?;
    let central_size = central.len() as u32;
    out.extend_from_slice(&central);
    let count = u16::try_from(entries.len())
        .map_err(|_| ArchiveError::TooLarge("the entry count".into()))?;
    put32(&mut out, 0x0605_4b50);
    put16(&mut out, 0); // this disk
    put16(&mut out, 0); // disk of the central directory
    put16(&mut out, count);
    put16(&mut out, count);
    put32(&mut out, central_size);
    put32(&mut out, central_offset);
    put16(&mut out, 0); // comment length
    if out.len() > MAX_SIZE {
        return Err(ArchiveError::TooLarge("the archive".into()));
    }
    Ok(out)
}

/// The fields a local header and a central record share, from "version needed" to the
/// extra-field length.
fn header_fields(out: &mut Vec<u8>, crc: u32, size: u32, name: &str) {
    put16(out, 20); // version needed: 2.0
    put16(out, 0); // flags (ASCII names, sizes in the header)
    put16(out, 0); // method: stored
    put16(out, 0); // time 00:00:00
    put16(out, (1 << 5) | 1); // date 1980-01-01, the earliest a ZIP can say
    put32(out, crc);
    put32(out, size); // compressed size
    put32(out, size); // uncompressed size
    put16(out, name.len() as u16);
    put16(out, 0); // extra-field length
}

fn check_name(name: &str, earlier: &[(String, Vec<u8>)]) -> Result<(), ArchiveError> {
    let bad = name.is_empty()
        || name.len() > 1024
        || !name.is_ascii()
        || name.starts_with('/')
        || name.contains('\\')
        || name
            .split('/')
            .any(|p| p.is_empty() || p == "." || p == "..")
        || earlier.iter().any(|(n, _)| n == name);
    if bad {
        Err(ArchiveError::BadName(name.to_string()))
    } else {
        Ok(())
    }
}

fn offset_u32(offset: usize, what: &str) -> Result<u32, ArchiveError> {
    u32::try_from(offset).map_err(|_| ArchiveError::TooLarge(what.to_string()))
}

fn put16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// CRC-32 (IEEE 802.3, reflected, as ZIP uses it) of `data`.
pub fn crc32(data: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut t = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            t[i] = c;
            i += 1;
        }
        t
    };
    let mut c = !0u32;
    for &b in data {
        c = TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_gives_the_standard_check_value() {
        // The CRC-32 check value of the ASCII digits "123456789" (the CRC catalogue).
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn an_archive_has_its_entries_and_directory_where_the_format_puts_them() {
        let entries = vec![
            ("a.txt".to_string(), b"hello".to_vec()),
            ("dir/b.bin".to_string(), vec![0u8, 1, 2]),
        ];
        let z = zip(&entries).unwrap();
        let le32 = |i: usize| u32::from_le_bytes(z[i..i + 4].try_into().unwrap());
        let le16 = |i: usize| u16::from_le_bytes(z[i..i + 2].try_into().unwrap());
        assert_eq!(le32(0), 0x0403_4b50);
        // First entry's data right after its 30-byte header and 5-byte name.
        assert_eq!(&z[35..40], b"hello");
        let eocd = z.len() - 22;
        assert_eq!(le32(eocd), 0x0605_4b50);
        assert_eq!(le16(eocd + 10), 2);
        let dir = le32(eocd + 16) as usize;
        assert_eq!(le32(dir), 0x0201_4b50);
        assert_eq!(le32(dir + 16), crc32(b"hello"));
        // Second local header at the offset its central record gives.
        let second = dir + 46 + 5;
        assert_eq!(le32(second), 0x0201_4b50);
        let off = le32(second + 42) as usize;
        assert_eq!(le32(off), 0x0403_4b50);
        assert_eq!(&z[off + 30..off + 39], b"dir/b.bin");
        // Same input, same bytes.
        assert_eq!(zip(&entries).unwrap(), z);
    }

    #[test]
    fn bad_names_are_refused() {
        for name in ["", "/abs", "a\\b", "a/../b", "a//b"] {
            let e = zip(&[(name.to_string(), vec![])]).unwrap_err();
            assert_eq!(e, ArchiveError::BadName(name.to_string()));
        }
        let twice = vec![("x".to_string(), vec![]), ("x".to_string(), vec![])];
        assert!(zip(&twice).is_err());
    }
}
