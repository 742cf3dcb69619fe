//! The MCAP structure of a record file, walked front to back with every length checked against
//! the bytes that are really there, every CRC the file carries verified, and every damaged or
//! skipped part of the file listed instead of dropped.
//!
//! Hand-written rather than the mcap crate's readers because those trust lengths read from the
//! file before checking them: a damaged record length inside a zstd chunk makes the linear
//! reader reserve that many bytes (an abort, or a `capacity overflow` panic), and the record
//! parsers reserve a damaged string length (up to 4 GiB) before reading it. Here a length is
//! compared with the bytes that hold it before anything is allocated, a chunk's stated size is
//! bounded by [`MAX_CHUNK_BYTES`] and decompression stops at it, and a damaged part of the file
//! is stepped over (by its length when the record framing holds, else by finding the next chunk
//! whose CRC verifies) so the rest of the file is still read.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;

use mcap::records::op;

/// The largest uncompressed chunk a record may hold [bytes]. The writer's chunks are 1 MiB by
/// default and it refuses a target above half of this; a chunk that states more is damaged.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// How much chunk content a file may hold per byte of its own, plus [`CONTENT_BASE`]: zerog's
/// records compress their JSON samples by less than ten; a hundred leaves room for other
/// tools' channels and stops a bomb's thousands.
const CONTENT_PER_FILE_BYTE: u64 = 100;
/// One largest chunk, whatever the file's size.
const CONTENT_BASE: u64 = MAX_CHUNK_BYTES;

/// zstd's default window limit (2^27 bytes): a frame asking for more is refused before the
/// decoder allocates its window.
const ZSTD_WINDOW_LOG_MAX: u32 = 27;

const MAGIC: &[u8] = mcap::MAGIC;
/// Opcode (1 byte) and record length (8 bytes).
const RECORD_HEADER: usize = 9;
/// A footer record: opcode, length, summary start, summary offset start, summary CRC.
const FOOTER_RECORD: usize = RECORD_HEADER + 8 + 8 + 4;

/// A channel as the file defines it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChannelDef {
    pub topic: String,
    pub message_encoding: String,
    /// Schema name and encoding, `None` for schema id 0.
    pub schema: Option<(String, String)>,
}

/// One message, in file order.
pub(crate) struct RawMessage {
    pub channel_id: u16,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// A part of the file that could not be read, before its times are put in record time.
#[derive(Clone, Debug)]
pub(crate) struct Gap {
    pub reason: String,
    /// Byte range `[start, end)` of the file, if the damage is at a known place.
    pub bytes: Option<(u64, u64)>,
    /// Log times `[first, last]` of the messages the damaged chunks held, when a CRC-checked
    /// summary says so.
    pub stated_times: Option<(u64, u64)>,
    /// How many messages had been read when the damage was met: the lost ones lie between
    /// message `at - 1` and message `at` in file order.
    pub at: Option<usize>,
}

/// What a walk through the file found.
#[derive(Default)]
pub(crate) struct Scan {
    pub messages: Vec<RawMessage>,
    pub channels: BTreeMap<u16, ChannelDef>,
    pub gaps: Vec<Gap>,
    /// The file ends before its MCAP end (no footer and end magic): a run that was cut off.
    pub truncated: bool,
}

/// A length-checked cursor over a record's body.
struct Fields<'a> {
    rest: &'a [u8],
}

/// What field of which record did not fit.
type Bad = &'static str;

impl<'a> Fields<'a> {
    fn new(rest: &'a [u8]) -> Self {
        Self { rest }
    }
    fn take(&mut self, n: u64, what: Bad) -> Result<&'a [u8], Bad> {
        if n > self.rest.len() as u64 {
            return Err(what);
        }
        let (head, tail) = self.rest.split_at(n as usize);
        self.rest = tail;
        Ok(head)
    }
    fn array<const N: usize>(&mut self, what: Bad) -> Result<[u8; N], Bad> {
        let bytes = self.take(N as u64, what)?;
        Ok(bytes.try_into().expect("N bytes"))
    }
    fn u16(&mut self, what: Bad) -> Result<u16, Bad> {
        self.array(what).map(u16::from_le_bytes)
    }
    fn u32(&mut self, what: Bad) -> Result<u32, Bad> {
        self.array(what).map(u32::from_le_bytes)
    }
    fn u64(&mut self, what: Bad) -> Result<u64, Bad> {
        self.array(what).map(u64::from_le_bytes)
    }
    fn string(&mut self, what: Bad) -> Result<&'a str, Bad> {
        let n = self.u32(what)?;
        std::str::from_utf8(self.take(n.into(), what)?).map_err(|_| what)
    }
    /// A u32 byte length and that many bytes, as their own cursor.
    fn sized(&mut self, what: Bad) -> Result<Fields<'a>, Bad> {
        let n = self.u32(what)?;
        Ok(Fields::new(self.take(n.into(), what)?))
    }
    fn done(&self, what: Bad) -> Result<(), Bad> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(what)
        }
    }
}

/// A string map (MCAP channel and metadata records): checked, not kept.
fn check_string_map(f: &mut Fields<'_>, what: Bad) -> Result<(), Bad> {
    let mut map = f.sized(what)?;
    while !map.rest.is_empty() {
        map.string(what)?;
        map.string(what)?;
    }
    Ok(())
}

/// A map of u16 keys to u64 values (chunk indexes, statistics).
fn int_map(f: &mut Fields<'_>, what: Bad) -> Result<BTreeMap<u16, u64>, Bad> {
    let mut map = f.sized(what)?;
    let mut out = BTreeMap::new();
    while !map.rest.is_empty() {
        let k = map.u16(what)?;
        let v = map.u64(what)?;
        if out.insert(k, v).is_some() {
            return Err(what);
        }
    }
    Ok(out)
}

/// One record in a byte range.
struct RawRecord<'a> {
    opcode: u8,
    body: &'a [u8],
    /// Offset of the record's first byte after it.
    end: usize,
}

enum Framing<'a> {
    Record(RawRecord<'a>),
    /// No bytes left.
    End,
    /// The record's header or body runs past the end of the bytes.
    Cut,
}

fn frame(buf: &[u8], pos: usize) -> Framing<'_> {
    let rest = &buf[pos.min(buf.len())..];
    if rest.is_empty() {
        return Framing::End;
    }
    if rest.len() < RECORD_HEADER {
        return Framing::Cut;
    }
    let opcode = rest[0];
    let len = u64::from_le_bytes(rest[1..RECORD_HEADER].try_into().expect("8 bytes"));
    if len > (rest.len() - RECORD_HEADER) as u64 {
        return Framing::Cut;
    }
    let len = len as usize;
    Framing::Record(RawRecord {
        opcode,
        body: &rest[RECORD_HEADER..RECORD_HEADER + len],
        end: pos + RECORD_HEADER + len,
    })
}

struct ChunkHeader<'a> {
    /// Bytes of the record body the header and compressed data take: a body longer than this
    /// has a damaged record length.
    content_len: usize,
    uncompressed_size: u64,
    crc: u32,
    compression: &'a str,
    compressed: &'a [u8],
}

fn chunk_header(body: &[u8]) -> Result<ChunkHeader<'_>, Bad> {
    let mut f = Fields::new(body);
    let what = "chunk header";
    // The chunk's message time range: the messages' own times are what the record uses.
    f.take(16, what)?;
    let uncompressed_size = f.u64(what)?;
    let crc = f.u32(what)?;
    let compression = f.string(what)?;
    let compressed_size = f.u64(what)?;
    let compressed = f.take(compressed_size, "chunk compressed size")?;
    Ok(ChunkHeader {
        content_len: body.len() - f.rest.len(),
        uncompressed_size,
        crc,
        compression,
        compressed,
    })
}

/// Decompresses a zstd chunk into at most `size` bytes, allocating as output arrives (not the
/// stated size up front: a damaged size allocates only what the data really decode to).
fn unzstd(compressed: &[u8], size: u64) -> Result<Vec<u8>, String> {
    let fail = |e: std::io::Error| format!("zstd data do not decode ({e})");
    let mut decoder = zstd::stream::read::Decoder::with_buffer(compressed).map_err(fail)?;
    decoder.window_log_max(ZSTD_WINDOW_LOG_MAX).map_err(fail)?;
    let mut out = Vec::new();
    decoder.take(size + 1).read_to_end(&mut out).map_err(fail)?;
    if out.len() as u64 != size {
        let found = if out.len() as u64 > size {
            "more".to_string()
        } else {
            out.len().to_string()
        };
        return Err(format!(
            "zstd data decode to {found} bytes, the chunk header states {size}"
        ));
    }
    Ok(out)
}

/// Schemas and channels seen so far.
#[derive(Default)]
struct Definitions {
    schemas: BTreeMap<u16, (String, String)>,
    channels: BTreeMap<u16, ChannelDef>,
}

/// A schema: its name and encoding.
type Schema = (String, String);

fn parse_schema(body: &[u8]) -> Result<(u16, Schema), String> {
    let what = "schema record";
    let parse = || -> Result<(u16, Schema), Bad> {
        let mut f = Fields::new(body);
        let id = f.u16(what)?;
        let name = f.string(what)?;
        let encoding = f.string(what)?;
        f.sized(what)?;
        f.done(what)?;
        Ok((id, (name.into(), encoding.into())))
    };
    let (id, schema) = parse().map_err(String::from)?;
    if id == 0 {
        return Err("schema record with id 0".into());
    }
    Ok((id, schema))
}

/// A channel record, its schema looked up by `schema_of`.
fn parse_channel(
    body: &[u8],
    schema_of: impl Fn(u16) -> Option<Schema>,
) -> Result<(u16, ChannelDef), String> {
    let what = "channel record";
    let parse = || -> Result<(u16, u16, String, String), Bad> {
        let mut f = Fields::new(body);
        let id = f.u16(what)?;
        let schema_id = f.u16(what)?;
        let topic = f.string(what)?;
        let encoding = f.string(what)?;
        check_string_map(&mut f, what)?;
        f.done(what)?;
        Ok((id, schema_id, topic.into(), encoding.into()))
    };
    let (id, schema_id, topic, message_encoding) = parse().map_err(String::from)?;
    let schema = match schema_id {
        0 => None,
        s => Some(
            schema_of(s)
                .ok_or_else(|| format!("channel {id} names schema {s}, not defined before it"))?,
        ),
    };
    let channel = ChannelDef {
        topic,
        message_encoding,
        schema,
    };
    Ok((id, channel))
}

/// A definition may be repeated (writers repeat them in every chunk), never changed.
fn check_redefinition<T: PartialEq>(
    known: Option<&T>,
    new: &T,
    kind: &str,
    id: u16,
) -> Result<(), String> {
    match known {
        Some(known) if known != new => Err(format!("{kind} {id} defined twice, differently")),
        _ => Ok(()),
    }
}

impl Definitions {
    fn schema(&mut self, body: &[u8]) -> Result<(), String> {
        let (id, schema) = parse_schema(body)?;
        check_redefinition(self.schemas.get(&id), &schema, "schema", id)?;
        self.schemas.insert(id, schema);
        Ok(())
    }

    fn channel(&mut self, body: &[u8]) -> Result<(), String> {
        let (id, channel) = parse_channel(body, |s| self.schemas.get(&s).cloned())?;
        check_redefinition(self.channels.get(&id), &channel, "channel", id)?;
        self.channels.insert(id, channel);
        Ok(())
    }

    fn take(&mut self, added: Definitions) {
        self.schemas.extend(added.schemas);
        self.channels.extend(added.channels);
    }
}

/// The schemas and channels one chunk defines, over those in effect before it: they take
/// effect only if the whole chunk reads. Kept apart rather than copying the definitions in
/// effect for each chunk, which made a file of many channels and many chunks quadratic.
struct ChunkDefinitions<'a> {
    in_effect: &'a Definitions,
    added: Definitions,
}

impl ChunkDefinitions<'_> {
    fn schema_of(&self, id: u16) -> Option<&Schema> {
        self.added
            .schemas
            .get(&id)
            .or_else(|| self.in_effect.schemas.get(&id))
    }

    fn has_channel(&self, id: u16) -> bool {
        self.added.channels.contains_key(&id) || self.in_effect.channels.contains_key(&id)
    }

    fn schema(&mut self, body: &[u8]) -> Result<(), String> {
        let (id, schema) = parse_schema(body)?;
        check_redefinition(self.schema_of(id), &schema, "schema", id)?;
        self.added.schemas.insert(id, schema);
        Ok(())
    }

    fn channel(&mut self, body: &[u8]) -> Result<(), String> {
        let (id, channel) = parse_channel(body, |s| self.schema_of(s).cloned())?;
        let known = self
            .added
            .channels
            .get(&id)
            .or_else(|| self.in_effect.channels.get(&id));
        check_redefinition(known, &channel, "channel", id)?;
        self.added.channels.insert(id, channel);
        Ok(())
    }
}

fn message(body: &[u8]) -> Result<RawMessage, Bad> {
    let what = "message record";
    let mut f = Fields::new(body);
    let channel_id = f.u16(what)?;
    let _sequence = f.u32(what)?;
    let log_time = f.u64(what)?;
    let _publish_time = f.u64(what)?;
    Ok(RawMessage {
        channel_id,
        log_time,
        data: f.rest.to_vec(),
    })
}

/// The records of one chunk: all of them, or the reason the chunk is damaged (a chunk is read
/// whole or not at all, so no half chunk of unverified messages gets in).
///
/// `budget` is the chunk content the scan may still decode or hash: each chunk's stated size
/// is taken from it before any work, so a file of small chunks that decompress to 256 MiB
/// each (a zstd bomb: 8 KiB of input each), or the resync's candidates, cannot make the scan
/// hold or hash more than a bounded multiple of the file.
fn read_chunk(body: &[u8], defs: &Definitions, budget: &mut u64) -> Result<ChunkContent, String> {
    let header = chunk_header(body).map_err(String::from)?;
    // No padding after the compressed data: the writer writes none, and accepting it would
    // let a damaged chunk length step over the records that follow.
    if header.content_len != body.len() {
        return Err(format!(
            "the chunk record is {} bytes long, its content {}",
            body.len(),
            header.content_len
        ));
    }
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "the chunk header states {} bytes uncompressed, more than the {} MiB a record chunk may hold",
            header.uncompressed_size,
            MAX_CHUNK_BYTES >> 20
        ));
    }
    if header.uncompressed_size > *budget {
        return Err(format!(
            "the chunks state more content than {CONTENT_PER_FILE_BYTE} times the file's size \
             plus {} MiB: not a record's data (a decompression bomb)",
            CONTENT_BASE >> 20
        ));
    }
    *budget -= header.uncompressed_size;
    let decompressed;
    let records: &[u8] = match header.compression {
        "" => {
            if header.compressed.len() as u64 != header.uncompressed_size {
                return Err("an uncompressed chunk whose two sizes differ".into());
            }
            header.compressed
        }
        "zstd" => {
            decompressed = unzstd(header.compressed, header.uncompressed_size)?;
            &decompressed
        }
        other => {
            return Err(format!(
                "chunk compression {} is not one this reader decodes (zstd or none)",
                crate::error::snippet(other)
            ));
        }
    };
    if header.crc != 0 {
        let calculated = crc32fast::hash(records);
        if calculated != header.crc {
            return Err(format!(
                "chunk CRC mismatch (stored {:#010x}, computed {calculated:#010x})",
                header.crc
            ));
        }
    }
    let mut local = ChunkDefinitions {
        in_effect: defs,
        added: Definitions::default(),
    };
    let mut messages = Vec::new();
    let mut pos = 0;
    loop {
        let record = match frame(records, pos) {
            Framing::End => break,
            Framing::Cut => return Err("a record inside the chunk runs past its end".into()),
            Framing::Record(r) => r,
        };
        match record.opcode {
            op::SCHEMA => local.schema(record.body)?,
            op::CHANNEL => local.channel(record.body)?,
            op::MESSAGE => {
                let m = message(record.body).map_err(String::from)?;
                if !local.has_channel(m.channel_id) {
                    return Err(format!(
                        "a message on channel {} before its channel record",
                        m.channel_id
                    ));
                }
                messages.push(m);
            }
            opcode => {
                return Err(format!(
                    "a record of type {opcode:#04x} inside a chunk, where only schemas, channels and messages belong"
                ));
            }
        }
        pos = record.end;
    }
    Ok(ChunkContent {
        messages,
        definitions: local.added,
    })
}

/// What a chunk that reads whole holds.
struct ChunkContent {
    messages: Vec<RawMessage>,
    /// The schemas and channels it defines, to take effect from it on.
    definitions: Definitions,
}

/// The length of a chunk record's content if its header is intact: where the next record
/// starts when the record's own length field was damaged.
fn chunk_content_len(body: &[u8]) -> Option<usize> {
    chunk_header(body).ok().map(|h| h.content_len)
}

struct ChunkIndex {
    start_time: u64,
    end_time: u64,
    offset: u64,
}

/// The summary section, read from the footer and accepted only if its CRC holds.
#[derive(Default)]
struct Summary {
    chunks: Vec<ChunkIndex>,
    /// The chunks' offsets, sorted: where a resync finds the next one.
    chunk_offsets: Vec<u64>,
    /// Messages per channel id, from the statistics record.
    counts: Option<BTreeMap<u16, u64>>,
    /// Where the summary starts (0: the file has none).
    start: u64,
}

/// The footer and summary of a file that ends with the MCAP magic: `Ok(None)` when the file
/// does not end like a complete MCAP file (cut short), `Err` when it does but its summary is
/// damaged.
fn read_summary(buf: &[u8]) -> Result<Option<Summary>, String> {
    if buf.len() < MAGIC.len() * 2 + FOOTER_RECORD || !buf.ends_with(MAGIC) {
        return Ok(None);
    }
    let footer_at = buf.len() - MAGIC.len() - FOOTER_RECORD;
    let footer = &buf[footer_at..buf.len() - MAGIC.len()];
    if footer[0] != op::FOOTER || footer[1..RECORD_HEADER] != 20u64.to_le_bytes() {
        return Err("the footer record before the end magic is damaged".into());
    }
    let mut f = Fields::new(&footer[RECORD_HEADER..]);
    let start = f.u64("footer").map_err(String::from)?;
    let _offsets = f.u64("footer").map_err(String::from)?;
    let crc = f.u32("footer").map_err(String::from)?;
    if start == 0 {
        return Ok(Some(Summary::default()));
    }
    if start < MAGIC.len() as u64 || start > footer_at as u64 {
        return Err(format!(
            "the footer puts the summary at byte {start}, outside the file's {} bytes",
            buf.len()
        ));
    }
    let start_at = start as usize;
    if crc != 0 {
        let calculated = crc32fast::hash(&buf[start_at..footer_at + RECORD_HEADER + 16]);
        if calculated != crc {
            return Err(format!(
                "summary CRC mismatch (stored {crc:#010x}, computed {calculated:#010x})"
            ));
        }
    }
    let section = &buf[start_at..footer_at];
    let mut summary = Summary {
        start,
        ..Summary::default()
    };
    let mut pos = 0;
    loop {
        let record = match frame(section, pos) {
            Framing::End => break,
            Framing::Cut => return Err("a summary record runs past the footer".into()),
            Framing::Record(r) => r,
        };
        let mut f = Fields::new(record.body);
        match record.opcode {
            op::CHUNK_INDEX => {
                let what = "chunk index record";
                let start_time = f.u64(what)?;
                let end_time = f.u64(what)?;
                let offset = f.u64(what)?;
                summary.chunks.push(ChunkIndex {
                    start_time,
                    end_time,
                    offset,
                });
            }
            op::STATISTICS => {
                let what = "statistics record";
                f.take(8 + 2 + 4 * 4 + 8 + 8, what)?;
                summary.counts = Some(int_map(&mut f, what)?);
            }
            _ => {}
        }
        pos = record.end;
    }
    summary.chunk_offsets = summary.chunks.iter().map(|c| c.offset).collect();
    summary.chunk_offsets.sort_unstable();
    Ok(Some(summary))
}

/// Where a resumed walk starts again after bytes whose framing cannot be trusted: the next chunk
/// listed in a CRC-checked summary, or else the next offset at which a chunk with a non-zero
/// CRC reads whole.
fn resync(
    data: &[u8],
    from: usize,
    summary: Option<&Summary>,
    defs: &Definitions,
    budget: &mut u64,
) -> Option<usize> {
    if let Some(s) = summary.filter(|s| s.start > 0) {
        let next = s.chunk_offsets.partition_point(|&o| o < from as u64);
        return s
            .chunk_offsets
            .get(next)
            .filter(|&&o| o < data.len() as u64)
            .map(|&o| o as usize);
    }
    (from..data.len()).find(|&p| {
        data[p] == op::CHUNK
            && matches!(frame(data, p), Framing::Record(r)
                if chunk_header(r.body).is_ok_and(|h| h.crc != 0)
                    && read_chunk(r.body, defs, budget).is_ok())
    })
}

/// A damaged stretch `[start, end)` of the data section, met after `at` messages.
fn gap(reason: String, start: usize, end: usize, at: usize) -> Gap {
    Gap {
        reason,
        bytes: Some((start as u64, end as u64)),
        stated_times: None,
        at: Some(at),
    }
}

/// Checks a record's layout without keeping it.
fn check_layout(opcode: u8, body: &[u8]) -> Result<(), Bad> {
    let mut f = Fields::new(body);
    match opcode {
        op::HEADER => {
            let what = "header record";
            f.string(what)?;
            f.string(what)?;
            f.done(what)
        }
        op::MESSAGE_INDEX => {
            let what = "message index record";
            f.u16(what)?;
            let entries = f.sized(what)?;
            f.done(what)?;
            if entries.rest.len() % 16 == 0 {
                Ok(())
            } else {
                Err(what)
            }
        }
        op::METADATA => {
            let what = "metadata record";
            f.string(what)?;
            check_string_map(&mut f, what)?;
            f.done(what)
        }
        op::ATTACHMENT => {
            let what = "attachment record";
            f.take(16, what)?;
            f.string(what)?;
            f.string(what)?;
            let len = f.u64(what)?;
            f.take(len, what)?;
            let covered = body.len() - f.rest.len();
            let crc = f.u32(what)?;
            f.done(what)?;
            if crc == 0 || crc32fast::hash(&body[..covered]) == crc {
                Ok(())
            } else {
                Err("attachment record (CRC mismatch)")
            }
        }
        op::DATA_END => {
            f.u32("data end record")?;
            f.done("data end record")
        }
        _ => Ok(()),
    }
}

/// Walks `buf`, an MCAP file that starts with the magic (checked by the caller).
pub(crate) fn scan(buf: &[u8]) -> Scan {
    let mut out = Scan::default();
    let mut defs = Definitions::default();
    let summary = match read_summary(buf) {
        Ok(s) => s,
        Err(reason) => {
            out.gaps.push(Gap {
                reason: format!("{reason}; the data section is read without it"),
                bytes: None,
                stated_times: None,
                at: None,
            });
            None
        }
    };
    let complete = buf.len() >= MAGIC.len() * 2 + FOOTER_RECORD && buf.ends_with(MAGIC);
    // The data section ends where the summary (or, without one, the footer) starts.
    let data_limit = match &summary {
        Some(s) if s.start > 0 => s.start as usize,
        Some(_) => buf.len() - MAGIC.len() - FOOTER_RECORD,
        None if complete => buf.len() - MAGIC.len(),
        None => buf.len(),
    };
    let data = &buf[..data_limit];
    let mut read_chunks = BTreeSet::new();
    let mut budget =
        CONTENT_BASE.saturating_add(CONTENT_PER_FILE_BYTE.saturating_mul(buf.len() as u64));
    let mut pos = MAGIC.len();
    let mut data_end_seen = false;
    // Damage found in the data section so far: a data-section CRC mismatch is news only
    // without it.
    let mut data_damage = 0usize;
    while pos < data_limit {
        let record = match frame(data, pos) {
            Framing::End => break,
            Framing::Cut => {
                // Past a record whose length runs beyond the data: a run cut off mid-record (the
                // exact prefix is what was read), unless a whole chunk follows, when the length
                // itself was damaged.
                let next = resync(data, pos + 1, summary.as_ref(), &defs, &mut budget);
                if next.is_none() && !complete {
                    out.truncated = true;
                    break;
                }
                let end = next.unwrap_or(data_limit);
                out.gaps.push(gap(
                    format!("the record at byte {pos} states a length beyond the data section"),
                    pos,
                    end,
                    out.messages.len(),
                ));
                data_damage += 1;
                pos = end;
                continue;
            }
            Framing::Record(r) => r,
        };
        let mut next = record.end;
        let damage = match record.opcode {
            op::HEADER if pos == MAGIC.len() => {
                check_layout(op::HEADER, record.body).map_err(|what| format!("a damaged {what}"))
            }
            op::SCHEMA => defs.schema(record.body),
            op::CHANNEL => defs.channel(record.body),
            op::MESSAGE => match message(record.body) {
                Ok(m) if defs.channels.contains_key(&m.channel_id) => {
                    out.messages.push(m);
                    Ok(())
                }
                Ok(m) => Err(format!(
                    "a message on channel {} before its channel record",
                    m.channel_id
                )),
                Err(what) => Err(format!("a damaged {what}")),
            },
            op::CHUNK => {
                // A record length longer than the chunk's content: the content still reads,
                // and the records after it start where the content ends.
                let body = match chunk_content_len(record.body) {
                    Some(n) if n < record.body.len() => {
                        out.gaps.push(gap(
                            format!(
                                "the chunk record at byte {pos} states {} bytes, its content holds {n}: read up to its content",
                                record.body.len()
                            ),
                            pos,
                            record.end,
                            out.messages.len(),
                        ));
                        data_damage += 1;
                        next = pos + RECORD_HEADER + n;
                        &record.body[..n]
                    }
                    _ => record.body,
                };
                match read_chunk(body, &defs, &mut budget) {
                    Ok(content) => {
                        out.messages.extend(content.messages);
                        defs.take(content.definitions);
                        read_chunks.insert(pos as u64);
                        Ok(())
                    }
                    Err(reason) => Err(format!("damaged chunk: {reason}")),
                }
            }
            op::MESSAGE_INDEX | op::METADATA | op::ATTACHMENT => {
                check_layout(record.opcode, record.body).map_err(|what| format!("a damaged {what}"))
            }
            op::DATA_END => {
                data_end_seen = true;
                match check_layout(op::DATA_END, record.body)
                    .and_then(|_| Fields::new(record.body).u32("data end record"))
                {
                    Ok(stored) if stored != 0 && data_damage == 0 => {
                        let calculated = crc32fast::hash(&buf[..pos]);
                        if calculated == stored {
                            Ok(())
                        } else {
                            Err(format!(
                                "data section CRC mismatch (stored {stored:#010x}, computed {calculated:#010x}) with every chunk reading: damage outside the chunks' messages"
                            ))
                        }
                    }
                    Ok(_) => Ok(()),
                    Err(what) => Err(format!("a damaged {what}")),
                }
            }
            opcode => Err(format!(
                "a record of type {opcode:#04x}, which a data section does not hold: skipped"
            )),
        };
        if let Err(reason) = damage {
            out.gaps
                .push(gap(reason, pos, record.end, out.messages.len()));
            data_damage += 1;
        }
        pos = next;
        if data_end_seen {
            break;
        }
    }
    if data_end_seen && pos < data_limit && summary.is_some() {
        // Records a writer put after its data end record: nothing reads them as data.
        out.gaps.push(gap(
            format!(
                "{} bytes after the data end record, where the summary or the footer belongs: not read",
                data_limit - pos
            ),
            pos,
            data_limit,
            out.messages.len(),
        ));
    }
    if !complete {
        out.truncated = true;
    } else if !data_end_seen {
        out.gaps.push(gap(
            "the data section has no data end record".into(),
            pos.min(data_limit),
            data_limit,
            out.messages.len(),
        ));
    }
    out.channels = defs.channels;
    if let Some(summary) = &summary {
        cross_check(&mut out, summary, &read_chunks);
    }
    out
}

/// What the CRC-checked summary lists but the walk did not read: its chunks' times go to the
/// gap that holds them, and a chunk or message count it lists and no gap accounts for is a gap
/// of its own.
fn cross_check(out: &mut Scan, summary: &Summary, read_chunks: &BTreeSet<u64>) {
    let walk_gaps = GapsByByte::new(&out.gaps);
    // The gaps this check adds, one per offset, after the walk's.
    let mut missing: BTreeMap<u64, usize> = BTreeMap::new();
    for chunk in summary
        .chunks
        .iter()
        .filter(|c| !read_chunks.contains(&c.offset))
    {
        let holder = walk_gaps
            .first_holding(chunk.offset)
            .or_else(|| missing.get(&chunk.offset).copied());
        match holder {
            Some(i) => {
                let g = &mut out.gaps[i];
                let (first, last) = g.stated_times.unwrap_or((chunk.start_time, chunk.end_time));
                g.stated_times = Some((first.min(chunk.start_time), last.max(chunk.end_time)));
            }
            None => {
                missing.insert(chunk.offset, out.gaps.len());
                out.gaps.push(Gap {
                    reason: format!(
                        "the chunk the summary lists at byte {} was not found there",
                        chunk.offset
                    ),
                    bytes: Some((chunk.offset, chunk.offset)),
                    stated_times: Some((chunk.start_time, chunk.end_time)),
                    at: None,
                });
            }
        }
    }
    if let Some(counts) = &summary.counts {
        let mut read: BTreeMap<u16, u64> = BTreeMap::new();
        for m in &out.messages {
            *read.entry(m.channel_id).or_default() += 1;
        }
        for (&channel, &expected) in counts {
            let found = read.get(&channel).copied().unwrap_or(0);
            if found != expected {
                let topic = out
                    .channels
                    .get(&channel)
                    .map(|c| crate::error::snippet(&c.topic))
                    .unwrap_or_else(|| "(undefined)".into());
                out.gaps.push(Gap {
                    reason: format!(
                        "channel {channel} {topic}: {found} messages read, the summary counts {expected}"
                    ),
                    bytes: None,
                    stated_times: None,
                    at: None,
                });
            }
        }
    }
}

/// The walk's gaps with a byte range, for finding the first that holds an offset (a byte
/// range `[start, end)`, an empty one holding its start) in logarithmic time. The walk
/// records gaps in file order, so their starts never decrease; their ends may, so the search
/// runs on the running maximum of the ends, which first exceeds an offset at the first gap
/// that ends past it.
struct GapsByByte {
    /// (start, running maximum of the ends, index in the scan's gaps), in walk order.
    entries: Vec<(u64, u64, usize)>,
}

impl GapsByByte {
    fn new(gaps: &[Gap]) -> Self {
        let mut reach = 0;
        let entries = gaps
            .iter()
            .enumerate()
            .filter_map(|(i, g)| {
                g.bytes
                    .map(|(start, end)| (start, end.max(start.saturating_add(1)), i))
            })
            .map(|(start, end, i)| {
                reach = u64::max(reach, end);
                (start, reach, i)
            })
            .collect();
        Self { entries }
    }

    fn first_holding(&self, offset: u64) -> Option<usize> {
        let started = self
            .entries
            .partition_point(|&(start, _, _)| start <= offset);
        let first = self.entries[..started].partition_point(|&(_, reach, _)| reach <= offset);
        self.entries
            .get(first)
            .filter(|_| first < started)
            .map(|&(_, _, i)| i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Chunks that state far more content than the file could compress (a zstd bomb states
    /// 256 MiB per 8 KiB) are refused once their sum passes the scan's bound, before any of
    /// them is decoded.
    #[test]
    fn chunks_stating_more_content_than_the_file_can_hold_are_a_bomb_not_data() {
        let stated = 200u64 << 20;
        let record = |opcode: u8, body: &[u8]| {
            let mut r = vec![opcode];
            r.extend_from_slice(&(body.len() as u64).to_le_bytes());
            r.extend_from_slice(body);
            r
        };
        let chunk = |junk: u8| {
            let mut body = Vec::new();
            body.extend_from_slice(&0u64.to_le_bytes());
            body.extend_from_slice(&0u64.to_le_bytes());
            body.extend_from_slice(&stated.to_le_bytes());
            body.extend_from_slice(&1u32.to_le_bytes());
            body.extend_from_slice(&4u32.to_le_bytes());
            body.extend_from_slice(b"zstd");
            body.extend_from_slice(&16u64.to_le_bytes());
            body.extend_from_slice(&[junk; 16]);
            record(op::CHUNK, &body)
        };
        let mut file = MAGIC.to_vec();
        file.extend(record(op::HEADER, &[0; 8]));
        file.extend(chunk(1));
        file.extend(chunk(2));
        let scanned = scan(&file);
        let reasons: Vec<&str> = scanned.gaps.iter().map(|g| g.reason.as_str()).collect();
        // The first chunk is decoded (and fails: junk), the second refused unread.
        assert!(
            reasons.iter().any(|r| r.contains("do not decode")),
            "{reasons:?}"
        );
        assert!(
            reasons.iter().any(|r| r.contains("decompression bomb")),
            "{reasons:?}"
        );
    }
}
