"""How much chunk content zerog's records hold per byte of file: the figure behind the record
reader's bound on chunk content (100 times the file's size plus one chunk, in
crates/record/src/mcap_scan.rs), read from each record's summary with the `mcap` package.

Usage: python tools/reliability/record_compression.py RECORD.mcap [...]
(e.g. the records/ of a `zerog bench` report)
"""

import os
import sys

from mcap.reader import make_reader


def main(paths):
    for path in paths:
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
        content = sum(c.uncompressed_size for c in summary.chunk_indexes)
        compressed = sum(c.compressed_size for c in summary.chunk_indexes)
        size = os.path.getsize(path)
        print(f"{path}: {size} bytes, chunk content {content} bytes: {content / size:.2f} per file byte, zstd ratio {content / compressed:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
