//! Times the record reader on crafted files built to hit super-linear paths of a scan: a file
//! that defines every channel id and then holds many one-message chunks (each chunk's
//! definitions are kept apart from those in effect, not a copy of them), and the same with a
//! damaged length before each chunk (each resync looks for the next chunk the summary lists).
//! Usage: cargo run --release -p zerog-record --example crafted_scan -- [chunks]
use std::time::Instant;

use zerog_record::{ReadOptions, read_record_bytes_with};

fn record(opcode: u8, body: &[u8], out: &mut Vec<u8>) {
    out.push(opcode);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
}

fn string(s: &str, out: &mut Vec<u8>) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn crafted(chunks: usize, damaged_lengths: bool) -> Vec<u8> {
    let mut out = mcap::MAGIC.to_vec();
    let mut body = Vec::new();
    string("", &mut body);
    string("crafted", &mut body);
    record(0x01, &body, &mut out);
    for id in 1..=u16::MAX {
        let mut body = id.to_le_bytes().to_vec();
        body.extend_from_slice(&0u16.to_le_bytes());
        string(&format!("/t{id}"), &mut body);
        string("json", &mut body);
        body.extend_from_slice(&0u32.to_le_bytes());
        record(0x04, &body, &mut out);
    }
    let mut offsets = Vec::new();
    for k in 0..chunks as u64 {
        if damaged_lengths {
            out.push(0x05);
            out.extend_from_slice(&u64::MAX.to_le_bytes());
        }
        let mut message = Vec::new();
        let mut body = 1u16.to_le_bytes().to_vec();
        body.extend_from_slice(&0u32.to_le_bytes());
        body.extend_from_slice(&k.to_le_bytes());
        body.extend_from_slice(&k.to_le_bytes());
        body.extend_from_slice(b"{}");
        record(0x05, &body, &mut message);
        let mut chunk = Vec::new();
        chunk.extend_from_slice(&k.to_le_bytes());
        chunk.extend_from_slice(&k.to_le_bytes());
        chunk.extend_from_slice(&(message.len() as u64).to_le_bytes());
        chunk.extend_from_slice(&crc32fast::hash(&message).to_le_bytes());
        string("", &mut chunk);
        chunk.extend_from_slice(&(message.len() as u64).to_le_bytes());
        chunk.extend_from_slice(&message);
        offsets.push((out.len() as u64, k));
        record(0x06, &chunk, &mut out);
    }
    record(0x0F, &0u32.to_le_bytes(), &mut out);
    let summary_start = out.len() as u64;
    for &(offset, k) in &offsets {
        let mut body = Vec::new();
        for v in [k, k, offset, 0] {
            body.extend_from_slice(&v.to_le_bytes());
        }
        // No message index offsets (an empty map), no message index, no compression.
        body.extend_from_slice(&0u32.to_le_bytes());
        body.extend_from_slice(&0u64.to_le_bytes());
        string("", &mut body);
        body.extend_from_slice(&[0u8; 8 + 8]);
        record(0x08, &body, &mut out);
    }
    let mut footer = summary_start.to_le_bytes().to_vec();
    footer.extend_from_slice(&[0u8; 12]);
    record(0x02, &footer, &mut out);
    out.extend_from_slice(mcap::MAGIC);
    out
}

fn main() {
    let chunks: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("chunks: a whole number"))
        .unwrap_or(20_000);
    println!("| file | bytes | chunks | read [s] | outcome |");
    println!("|---|---:|---:|---:|---|");
    for (name, damaged) in [
        ("65 535 channels, then one-message chunks", false),
        ("the same, a damaged length before each chunk", true),
    ] {
        let bytes = crafted(chunks, damaged);
        let start = Instant::now();
        let outcome =
            match read_record_bytes_with(&bytes, "crafted", &ReadOptions { accept_gaps: true }) {
                Ok(_) => "read".to_string(),
                Err(e) => {
                    let text = e.to_string();
                    format!("typed error ({} characters)", text.len())
                }
            };
        println!(
            "| {name} | {} | {chunks} | {:.3} | {outcome} |",
            bytes.len(),
            start.elapsed().as_secs_f64()
        );
    }
}
