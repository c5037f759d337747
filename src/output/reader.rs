//! Reading a gearsweep MCAP file back, verified: the one way every reader
//! (compare, merge, sweep --resume, inspect) gets a file's bytes.
//!
//! What the mcap 0.26 crate checks on its own: `MessageStream` and
//! `read::LinearReader` check an attachment's CRC (when non-zero), and a chunk's
//! `uncompressed_crc` only with `read::Options::ValidateChunkCrcs` (after the
//! chunk's messages were yielded); never the data-section CRC (DataEnd) nor the
//! summary CRC (Footer), and no limit on a record's claimed length. So
//! [`verify`] drives `mcap::sans_io::LinearReader` itself with every check on:
//! each chunk's CRC before any of its records (`prevalidate_chunk_crcs`), the
//! data-section and summary-section CRCs, nothing after the end magic, each
//! record parsed (attachment CRCs), and no record, compressed or decompressed
//! chunk longer than [`MAX_RECORD_BYTES`]. Only a file that passes is handed on.
//!
//! Bounded memory: [`read_bounded`] refuses what is not a regular file (a
//! device, a FIFO) and a file over [`MAX_FILE_BYTES`], and reads at most that
//! much even if the file grows; [`verify`] then never buffers more than
//! [`MAX_RECORD_BYTES`] beyond the file, whatever a length field claims.

use std::io::Read;
use std::path::Path;

use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::OutputError;

/// The largest file a reader accepts, in bytes (4 GiB): the file is held in
/// memory whole.
pub const MAX_FILE_BYTES: u64 = 4 << 30;

/// The largest record, compressed chunk or decompressed chunk a reader
/// accepts, in bytes (256 MiB); gearsweep writes 1 MiB chunks.
pub const MAX_RECORD_BYTES: usize = 256 << 20;

/// The largest text file (a configuration, a `numbers.json`, an evaluation
/// log) a command reads, in bytes (64 MiB).
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// The bytes of `path`, refused unless it is a regular file of at most
/// [`MAX_FILE_BYTES`].
pub fn read_bounded(path: &Path) -> Result<Vec<u8>, OutputError> {
    read_at_most(path, MAX_FILE_BYTES)
}

/// The UTF-8 text of `path`, refused unless it is a regular file of at most
/// [`MAX_TEXT_BYTES`] (`--config /dev/zero` would be read until memory ran
/// out; a FIFO would block).
pub fn read_text(path: &Path) -> Result<String, OutputError> {
    let bytes = read_at_most(path, MAX_TEXT_BYTES)?;
    String::from_utf8(bytes).map_err(|_| OutputError::Read {
        path: path.to_path_buf(),
        error: std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"),
    })
}

/// The bytes of `path`, refused unless it is a regular file of at most
/// `limit` bytes; at most `limit` + 1 are read even if it grows.
fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>, OutputError> {
    let read_error = |error| OutputError::Read {
        path: path.to_path_buf(),
        error,
    };
    let not_regular = || OutputError::NotRegularFile {
        path: path.to_path_buf(),
    };
    // The path first, since opening a FIFO waits for a writer; then the opened
    // file, so that what is read is what was checked.
    if !std::fs::metadata(path).map_err(read_error)?.is_file() {
        return Err(not_regular());
    }
    let file = std::fs::File::open(path).map_err(read_error)?;
    let metadata = file.metadata().map_err(read_error)?;
    if !metadata.is_file() {
        return Err(not_regular());
    }
    let too_large = |bytes| OutputError::TooLarge {
        path: path.to_path_buf(),
        bytes,
        limit,
    };
    if metadata.len() > limit {
        return Err(too_large(metadata.len()));
    }
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The bytes of `path`, read with [`read_bounded`], once they pass [`verify`].
pub fn read_verified(path: &Path) -> Result<Vec<u8>, OutputError> {
    let bytes = read_bounded(path)?;
    verify(&bytes).map_err(|error| {
        if let mcap::McapError::UnsupportedCompression(compression) = &error {
            return OutputError::UnsupportedCompression {
                path: path.to_path_buf(),
                compression: compression.clone(),
            };
        }
        if bytes.starts_with(mcap::MAGIC) {
            OutputError::Damaged {
                path: path.to_path_buf(),
                error,
            }
        } else {
            OutputError::NotMcap {
                path: path.to_path_buf(),
                error,
            }
        }
    })?;
    Ok(bytes)
}

/// Checks all of `bytes` as an MCAP file: see the module's documentation.
pub fn verify(bytes: &[u8]) -> Result<(), mcap::McapError> {
    for_each_verified_record(bytes, |_| {})
}

/// Hands each record of `bytes` to `each`, a chunk's records only once the
/// chunk's CRC matched, and ends with the first check that fails (none past
/// it are read). Records outside chunks are covered by the data-section or
/// summary CRC, known only at the DataEnd or Footer record that follows them.
pub fn for_each_verified_record(
    bytes: &[u8],
    mut each: impl FnMut(mcap::records::Record<'_>),
) -> Result<(), mcap::McapError> {
    let options = LinearReaderOptions::default()
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_check_finishes_after_end_magic(true)
        .with_record_length_limit(MAX_RECORD_BYTES);
    let mut reader = LinearReader::new_with_options(options);
    // The reader sees the file up to its first chunk that fails the checks
    // mcap 0.26 leaves out (see [`first_bad_chunk`]); that chunk's error
    // ends the read there.
    let (end, bad_chunk) = match first_bad_chunk(bytes) {
        Some((at, error)) => (at, Some(error)),
        None => (bytes.len(), None),
    };
    let mut rest = &bytes[..end];
    let mut footer_seen = false;
    while let Some(event) = reader.next_event() {
        let event = match (event, bad_chunk.as_ref()) {
            (Err(mcap::McapError::UnexpectedEof), Some(_)) => break,
            (event, _) => event,
        };
        match event? {
            LinearReadEvent::ReadRequest(need) => {
                // A request past the end is answered with what is left (0 at
                // the end), which the reader reports as an unexpected end.
                let len = need.min(rest.len());
                reader.insert(len).copy_from_slice(&rest[..len]);
                reader.notify_read(len);
                rest = &rest[len..];
            }
            LinearReadEvent::Record { opcode, data } => {
                footer_seen |= opcode == mcap::records::op::FOOTER;
                if opcode == mcap::records::op::ATTACHMENT {
                    let needed = attachment_minimum_len(data);
                    if needed > data.len() {
                        return Err(mcap::McapError::BadAttachmentLength {
                            header: needed as u64,
                            available: data.len() as u64,
                        });
                    }
                }
                if let Some(claimed) = length_beyond_record(opcode, data) {
                    return Err(mcap::McapError::RecordTooLarge {
                        opcode,
                        len: claimed,
                    });
                }
                each(mcap::parse_record(opcode, data)?);
            }
        }
    }
    if let Some(error) = bad_chunk {
        return Err(error);
    }
    if !footer_seen {
        return Err(mcap::McapError::UnexpectedEof);
    }
    Ok(())
}

/// The offset and error of the first chunk in `bytes` that mcap 0.26 would
/// pass unchecked or panic on: a chunk whose CRC field is 0 (the reader then
/// skips the check; gearsweep always writes one), or one whose records do not
/// tile its data (an uncompressed chunk's inner record running past the
/// chunk's end makes the reader subtract past zero: found by `cargo fuzz`).
/// Also a chunk whose records claim more than its record holds. Walks the
/// top-level records from the start; stops, finding nothing, at the first
/// record cut short or at the summary (the reader reports those).
fn first_bad_chunk(bytes: &[u8]) -> Option<(usize, mcap::McapError)> {
    let u32_at = |at: usize| -> Option<u64> {
        Some(u32::from_le_bytes(bytes.get(at..at.checked_add(4)?)?.try_into().ok()?) as u64)
    };
    let u64_at = |at: usize| -> Option<u64> {
        Some(u64::from_le_bytes(
            bytes.get(at..at.checked_add(8)?)?.try_into().ok()?,
        ))
    };
    let mut at = mcap::MAGIC.len();
    loop {
        let opcode = *bytes.get(at)?;
        let body = at.checked_add(9)?;
        let end = body.checked_add(usize::try_from(u64_at(at + 1)?).ok()?)?;
        if opcode == mcap::records::op::DATA_END {
            return None;
        }
        // A chunk is checked even when its record claims more than the file
        // holds: mcap reads its records as far as they go.
        if opcode == mcap::records::op::CHUNK {
            // start, end, uncompressed size (8 each), CRC (4), compression, records.
            let crc = u32_at(body + 24)?;
            let compression_len = usize::try_from(u32_at(body + 28)?).ok()?;
            let records_len_at = body.checked_add(32)?.checked_add(compression_len)?;
            let records_len = usize::try_from(u64_at(records_len_at)?).ok()?;
            let records = records_len_at.checked_add(8)?;
            let records_end = records.checked_add(records_len)?;
            if records_end > end {
                let error = mcap::McapError::BadChunkLength {
                    header: records_len as u64,
                    available: end.saturating_sub(records) as u64,
                };
                return Some((at, error));
            }
            if records_end > bytes.len() {
                return None;
            }
            if crc == 0 {
                let calculated = crc32fast::hash(&bytes[records..records_end]);
                return Some((
                    at,
                    mcap::McapError::BadChunkCrc {
                        saved: 0,
                        calculated,
                    },
                ));
            }
            if compression_len == 0 && !records_tile(&bytes[records..records_end]) {
                return Some((at, mcap::McapError::UnexpectedEoc));
            }
        }
        if end > bytes.len() {
            return None;
        }
        at = end;
    }
}

/// Whether `data` is a whole number of records (opcode, u64 length, body).
fn records_tile(mut data: &[u8]) -> bool {
    while !data.is_empty() {
        let Some(len) = data
            .get(1..9)
            .and_then(|b| b.try_into().ok())
            .map(u64::from_le_bytes)
            .and_then(|len| usize::try_from(len).ok())
            .and_then(|len| len.checked_add(9))
        else {
            return false;
        };
        if len > data.len() {
            return false;
        }
        data = &data[len..];
    }
    true
}

/// One field of a record body as the MCAP specification lays it out: fixed
/// bytes, or a length (u32 or u64) and that many bytes.
#[derive(Clone, Copy)]
enum Field {
    Fixed(usize),
    /// A string or byte array with a u32 length.
    Bytes32,
    /// A byte array with a u64 length.
    Bytes64,
    /// A map of strings with a u32 length in bytes: strings inside too.
    StringMap,
    /// Entries of this many bytes with a u32 length in bytes: mcap reads
    /// whole entries, past the length when it is not a multiple.
    Entries32(usize),
}

/// The fields of a record with a length-prefixed field, up to the last one
/// that has a length (nothing for records of fixed size and messages).
fn layout(opcode: u8) -> &'static [Field] {
    use mcap::records::op;
    use Field::*;
    match opcode {
        op::HEADER => &[Bytes32, Bytes32],
        op::SCHEMA => &[Fixed(2), Bytes32, Bytes32, Bytes32],
        op::CHANNEL => &[Fixed(4), Bytes32, Bytes32, StringMap],
        op::CHUNK => &[Fixed(28), Bytes32, Bytes64],
        op::MESSAGE_INDEX => &[Fixed(2), Entries32(16)],
        op::CHUNK_INDEX => &[Fixed(32), Entries32(10), Fixed(8), Bytes32],
        op::ATTACHMENT => &[Fixed(16), Bytes32, Bytes32, Bytes64],
        op::ATTACHMENT_INDEX => &[Fixed(40), Bytes32, Bytes32],
        op::STATISTICS => &[Fixed(42), Entries32(10)],
        op::METADATA => &[Bytes32, StringMap],
        op::METADATA_INDEX => &[Fixed(16), Bytes32],
        _ => &[],
    }
}

/// The first length field of the record `body` that claims more bytes than
/// follow it in the body (None: every one fits). mcap 0.26's parser reserves
/// a string's or byte array's claimed length before reading it, so a damaged
/// length would ask for up to 4 GiB however short the record (found by
/// `cargo fuzz` on the sweep_file target: a Header's string claiming 3.4 GB).
fn length_beyond_record(opcode: u8, body: &[u8]) -> Option<u64> {
    let mut rest = body;
    let take_len = |rest: &mut &[u8], width: usize| -> Option<u64> {
        let bytes = rest.get(..width)?;
        let len = match width {
            4 => u32::from_le_bytes(bytes.try_into().ok()?) as u64,
            _ => u64::from_le_bytes(bytes.try_into().ok()?),
        };
        *rest = &rest[width..];
        Some(len)
    };
    // Whether `len` bytes follow; if so, steps over them.
    let skip = |rest: &mut &[u8], len: u64| -> bool {
        match usize::try_from(len).ok().filter(|len| *len <= rest.len()) {
            Some(len) => {
                *rest = &rest[len..];
                true
            }
            None => false,
        }
    };
    for field in layout(opcode) {
        match *field {
            Field::Fixed(n) => {
                if !skip(&mut rest, n as u64) {
                    // Too short for its fixed fields: the parser says so.
                    return None;
                }
            }
            Field::Entries32(size) => {
                let len = take_len(&mut rest, 4)?;
                if len % size as u64 != 0 || !skip(&mut rest, len) {
                    return Some(len);
                }
            }
            Field::Bytes32 | Field::Bytes64 | Field::StringMap => {
                let width = if matches!(field, Field::Bytes64) {
                    8
                } else {
                    4
                };
                let len = take_len(&mut rest, width)?;
                let start = rest;
                if !skip(&mut rest, len) {
                    return Some(len);
                }
                if matches!(field, Field::StringMap) {
                    let mut map = &start[..len as usize];
                    while !map.is_empty() {
                        // A length cut by the map's end would be read from
                        // the bytes after it: refused too.
                        let Some(entry) = take_len(&mut map, 4) else {
                            return Some(len);
                        };
                        if !skip(&mut map, entry) {
                            return Some(entry);
                        }
                    }
                }
            }
        }
    }
    None
}

/// The length an attachment record's body needs for its header, data length
/// and CRC (`usize::MAX` where its string lengths cannot be read): mcap 0.26's
/// `parse_record` slices `body[header_len..len - 4]` unchecked and panics on a
/// body shorter than that (found by the mutation fuzz).
fn attachment_minimum_len(body: &[u8]) -> usize {
    let u32_at = |at: usize| -> Option<usize> {
        let bytes = body.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes(bytes.try_into().ok()?) as usize)
    };
    // log time, create time (8 each), name (u32 length + bytes), media type
    // (u32 length + bytes), data length (8), ..., CRC (4).
    let header_len = || -> Option<usize> {
        let name_end = 16usize.checked_add(4)?.checked_add(u32_at(16)?)?;
        let media_end = name_end.checked_add(4)?.checked_add(u32_at(name_end)?)?;
        media_end.checked_add(8)?.checked_add(4)
    };
    header_len().unwrap_or(usize::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_attachment_too_short_for_its_header_is_refused_not_a_panic() {
        // log and create time, name "a", media type "", data length 0: no CRC.
        let mut body = vec![0u8; 16];
        body.extend_from_slice(&1u32.to_le_bytes());
        body.push(b'a');
        body.extend_from_slice(&0u32.to_le_bytes());
        body.extend_from_slice(&0u64.to_le_bytes());
        assert!(attachment_minimum_len(&body) > body.len());
        body.extend_from_slice(&0u32.to_le_bytes());
        assert_eq!(attachment_minimum_len(&body), body.len());
        assert!(mcap::parse_record(mcap::records::op::ATTACHMENT, &body).is_ok());
        assert_eq!(attachment_minimum_len(&body[..10]), usize::MAX);
    }

    /// A one-message MCAP file and the offset of its (only) chunk record.
    fn one_chunk_file() -> (Vec<u8>, usize) {
        let mut cursor = std::io::Cursor::new(Vec::new());
        let mut writer = mcap::WriteOptions::new()
            .compression(None)
            .create(&mut cursor)
            .expect("writer");
        let channel = writer
            .add_channel(0, "/t", "raw", &Default::default())
            .expect("channel");
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 1,
            log_time: 1,
            publish_time: 1,
        };
        writer
            .write_to_known_channel(&header, b"payload")
            .expect("message");
        writer.finish().expect("finish");
        drop(writer);
        let bytes = cursor.into_inner();
        let at = (8..bytes.len())
            .find(|&i| bytes[i] == mcap::records::op::CHUNK)
            .expect("a chunk");
        (bytes, at)
    }

    /// A chunk whose CRC field is 0 (mcap skips the check) is refused; so is
    /// one whose inner record runs past its end with a matching CRC (mcap
    /// 0.26 subtracted past zero: the panic cargo fuzz found).
    #[test]
    fn a_chunk_without_a_crc_or_with_records_past_its_end_is_refused() {
        let (good, at) = one_chunk_file();
        verify(&good).expect("the file verifies");
        let body = at + 9;
        let crc_at = body + 24;
        let records = body + 32 + 8; // no compression string
        let mut no_crc = good.clone();
        no_crc[crc_at..crc_at + 4].copy_from_slice(&0u32.to_le_bytes());
        assert!(matches!(
            verify(&no_crc),
            Err(mcap::McapError::BadChunkCrc { saved: 0, .. })
        ));
        let records_len = u64::from_le_bytes(good[records - 8..records].try_into().expect("8"));
        let mut overrun = good.clone();
        // The first inner record (a schema or channel) claims 1 byte more.
        let len_at = records + 1;
        let len = u64::from_le_bytes(overrun[len_at..len_at + 8].try_into().expect("8"));
        overrun[len_at..len_at + 8].copy_from_slice(&(len + 1).to_le_bytes());
        let data = &overrun[records..records + records_len as usize];
        let crc = crc32fast::hash(data);
        overrun[crc_at..crc_at + 4].copy_from_slice(&crc.to_le_bytes());
        assert!(matches!(
            verify(&overrun),
            Err(mcap::McapError::UnexpectedEoc)
        ));
    }

    /// The input cargo fuzz found: a Header whose string claims 3.4 GB, in a
    /// record of a few bytes, is refused without the allocation; so is a
    /// string inside a metadata map; lengths that fit pass.
    #[test]
    fn a_length_field_beyond_its_record_is_refused_before_parsing() {
        use mcap::records::op;
        let string = |text: &str| {
            let mut bytes = (text.len() as u32).to_le_bytes().to_vec();
            bytes.extend_from_slice(text.as_bytes());
            bytes
        };
        let header = [string("profile"), string("library")].concat();
        assert_eq!(length_beyond_record(op::HEADER, &header), None);
        let mut huge = header.clone();
        huge[..4].copy_from_slice(&3_416_181_189u32.to_le_bytes());
        assert_eq!(length_beyond_record(op::HEADER, &huge), Some(3_416_181_189));
        let entries = [string("key"), string("value")].concat();
        let map = [(entries.len() as u32).to_le_bytes().to_vec(), entries].concat();
        let metadata = [string("sweep"), map.clone()].concat();
        assert_eq!(length_beyond_record(op::METADATA, &metadata), None);
        let mut bad_key = metadata.clone();
        let key_at = string("sweep").len() + 4;
        bad_key[key_at..key_at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(
            length_beyond_record(op::METADATA, &bad_key),
            Some(u32::MAX as u64)
        );
        // A chunk index whose offsets map is not whole entries (mcap reads
        // the last one past the map, into the compression string's length).
        let chunk_index = [
            vec![0u8; 32],
            5u32.to_le_bytes().to_vec(),
            vec![0u8; 5 + 8],
            string("none"),
            vec![0u8; 16],
        ]
        .concat();
        assert_eq!(length_beyond_record(op::CHUNK_INDEX, &chunk_index), Some(5));
        // A truncated input goes to the parser, which reports it.
        assert_eq!(length_beyond_record(op::HEADER, &header[..2]), None);
    }
}
