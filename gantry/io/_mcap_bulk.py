"""An MCAP file written from whole channels at once (private; used by :mod:`gantry.io.mcap_log`).

The ``mcap`` package's ``Writer`` takes one message per Python call, which
costs more than a simulation produces its samples. Here every channel's
messages share one byte template with the doubles at fixed offsets, and the
message records (the template repeated, the per-message fields written
through strided views), their message indexes and the chunks are assembled
with numpy; the
other records (header, schemas, channels, chunk envelope, chunk index,
statistics, metadata, summary offsets, footer) are serialized by the
``mcap.records`` classes, so the container follows the MCAP specification
(https://mcap.dev/spec) exactly as the package writes it (the Chunk record's
envelope is packed here, to spare copies of its data): chunked, indexed,
CRCs on, summary with repeated schemas and channels.

Messages are written sample-major (for each sample, every channel in order),
i.e. in log-time order.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from typing import Mapping

import numpy as np

#: uncompressed bytes per chunk (the mcap Writer's default)
CHUNK_SIZE = 1024 * 1024
#: zstd level: the records of a 1 s run (690 kB) compress to 31 % at level 3 (the mcap package's
#: default, 1.9 ms) and to 35 % at -3 (0.9 ms), measured on the 2-core reference machine
ZSTD_LEVEL = -3

_MESSAGE_HEADER = np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel_id", "<u2"), ("sequence", "<u4"),
                            ("log_time", "<u8"), ("publish_time", "<u8")])
_INDEX_ENTRY = np.dtype([("log_time", "<u8"), ("offset", "<u8")])
assert _MESSAGE_HEADER.itemsize == 31    # packed, as in the specification: opcode, length, channel id at 9,
                                         # sequence at 11, log time at 15, publish time at 23


@dataclass(frozen=True)
class BulkChannel:
    """One channel and all its messages: a fixed byte template with doubles filled in.

    Attributes
    ----------
    topic, message_encoding : str
        Channel topic and message encoding (e.g. "protobuf").
    schema_name, schema_encoding : str
        Schema name and encoding (e.g. "gantry.Joint", "protobuf").
    schema_data : bytes
        The schema (e.g. a serialized FileDescriptorSet).
    template : bytes
        The bytes of one message with every double zero (all messages have this length).
    value_offsets : sequence of int
        Byte offset in the message of each little-endian double.
    values : ndarray, shape (n, len(value_offsets))
        Message i gets ``values[i, j]`` at ``value_offsets[j]``.
    """

    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    template: bytes
    value_offsets: tuple[int, ...]
    values: np.ndarray


def _column(rows: np.ndarray, offset: int, dtype: str) -> np.ndarray:
    """A (possibly unaligned) strided view of one little-endian field at ``offset`` in every row of ``rows``."""
    return np.ndarray(shape=(rows.shape[0],), dtype=dtype, buffer=rows, offset=offset, strides=(rows.shape[1],))


def _compress(data, compression: str):
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(data)
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.compress(data)
    return data


def mcap_bytes(channels: list[BulkChannel], log_time_ns: np.ndarray, sequence: np.ndarray, *,
               metadata: Mapping[str, Mapping[str, str]], compression: str = "zstd",
               library: str = "gantry") -> bytearray:
    """Serialize ``channels`` (message i of every channel at ``log_time_ns[i]``) and ``metadata`` as MCAP.

    Parameters
    ----------
    channels : list of BulkChannel
        Channel ids are 1, 2, ... and schema ids 1, 2, ... in list order.
    log_time_ns, sequence : ndarray of int, shape (n,)
        Log time (also used as publish time) and sequence number of sample i.
    metadata : mapping of str -> mapping of str -> str
        Metadata records by name.
    compression : {"zstd", "lz4", "none"}
        Chunk compression.
    library : str
        The header's library field.
    """
    from mcap.data_stream import RecordBuilder
    from mcap.opcode import Opcode
    from mcap.records import (Channel, ChunkIndex, DataEnd, Footer, Header, Metadata, MetadataIndex, Schema,
                              Statistics, SummaryOffset)
    from mcap.writer import MCAP0_MAGIC

    n = int(log_time_ns.size)
    log_time_ns = np.asarray(log_time_ns, dtype=np.uint64)
    out = bytearray(MCAP0_MAGIC)
    rb = RecordBuilder()

    def flush() -> None:
        out.extend(rb.end())

    Header(profile="", library=library).write(rb)
    schemas = [Schema(id=i + 1, name=c.schema_name, encoding=c.schema_encoding, data=c.schema_data)
               for i, c in enumerate(channels)]
    chans = [Channel(id=i + 1, topic=c.topic, message_encoding=c.message_encoding, schema_id=i + 1, metadata={})
             for i, c in enumerate(channels)]
    for rec in schemas + chans:
        rec.write(rb)
    flush()

    # ---- every sample's records back to back: one row of `block` bytes per sample
    sizes = [_MESSAGE_HEADER.itemsize + len(c.template) for c in channels]
    starts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.uint64)[:-1]
    block = int(sum(sizes))
    template = bytearray()
    for i, c in enumerate(channels):
        head = np.zeros(1, dtype=_MESSAGE_HEADER)
        head["opcode"] = int(Opcode.MESSAGE)
        head["length"] = sizes[i] - 9          # the record length counts neither opcode nor length
        head["channel_id"] = i + 1
        template += head.tobytes() + c.template
    rows = np.empty((n, block), dtype=np.uint8)
    rows[:] = np.frombuffer(bytes(template), dtype=np.uint8)
    sequence = np.asarray(sequence, dtype=np.uint32)
    for i, c in enumerate(channels):
        head = int(starts[i])
        _column(rows, head + 11, "<u4")[:] = sequence     # header: opcode 0, length 1, channel id 9
        _column(rows, head + 15, "<u8")[:] = log_time_ns  # log time
        _column(rows, head + 23, "<u8")[:] = log_time_ns  # publish time
        values = np.asarray(c.values, dtype=np.float64).reshape(n, -1)
        for j, off in enumerate(c.value_offsets):
            _column(rows, head + _MESSAGE_HEADER.itemsize + off, "<f8")[:] = values[:, j]

    chunk_indexes = []
    per_chunk = max(1, CHUNK_SIZE // max(block, 1))
    for s0 in range(0, n, per_chunk):
        s1 = min(n, s0 + per_chunk)
        records = memoryview(rows[s0:s1]).cast("B")
        data = _compress(records, compression)
        t0, t1 = int(log_time_ns[s0]), int(log_time_ns[s1 - 1])
        chunk_start = len(out)
        # the Chunk record of the specification, written here to spare copies of its records:
        # start time, end time, uncompressed size, uncompressed CRC, compression, records length, records
        name = b"" if compression == "none" else compression.encode()
        fields = struct.pack("<QQQI", t0, t1, len(records), zlib.crc32(records)) + struct.pack("<I", len(name)) + name
        out += struct.pack("<BQ", int(Opcode.CHUNK), len(fields) + 8 + len(data)) + fields
        out += struct.pack("<Q", len(data))
        out += data
        chunk_length = len(out) - chunk_start
        # message index records of this chunk: (log time, offset in the uncompressed records) per channel
        index_start = len(out)
        m = s1 - s0
        index = np.empty(len(channels), dtype=np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel_id", "<u2"),
                                                        ("records_length", "<u4"), ("entries", _INDEX_ENTRY, (m,))]))
        index["opcode"] = int(Opcode.MESSAGE_INDEX)
        index["length"] = 2 + 4 + 16 * m
        index["channel_id"] = np.arange(1, len(channels) + 1)
        index["records_length"] = 16 * m
        index["entries"]["log_time"] = log_time_ns[s0:s1]
        index["entries"]["offset"] = (np.arange(m, dtype=np.uint64) * np.uint64(block))[None, :] + starts[:, None]
        offsets = {i + 1: index_start + i * index.itemsize for i in range(len(channels))}
        out.extend(index.tobytes())
        chunk_indexes.append(ChunkIndex(
            message_start_time=t0, message_end_time=t1, chunk_start_offset=chunk_start, chunk_length=chunk_length,
            message_index_offsets=offsets, message_index_length=len(out) - index_start,
            compression="" if compression == "none" else compression, compressed_size=len(data),
            uncompressed_size=len(records)))

    metadata_indexes = []
    for name, data_map in metadata.items():
        offset = len(out)
        Metadata(name=name, metadata=dict(data_map)).write(rb)
        flush()
        metadata_indexes.append(MetadataIndex(offset=offset, length=len(out) - offset, name=name))
    DataEnd(data_section_crc=0).write(rb)
    flush()

    # ---- summary section: repeated schemas and channels, statistics, chunk and metadata indexes
    summary_start = len(out)
    groups = []
    stats = Statistics(message_count=n * len(channels), schema_count=len(schemas), channel_count=len(chans),
                       attachment_count=0, metadata_count=len(metadata_indexes), chunk_count=len(chunk_indexes),
                       message_start_time=int(log_time_ns[0]) if n else 0,
                       message_end_time=int(log_time_ns[-1]) if n else 0,
                       channel_message_counts={c.id: n for c in chans})
    for opcode, recs in ((Opcode.SCHEMA, schemas), (Opcode.CHANNEL, chans), (Opcode.STATISTICS, [stats]),
                         (Opcode.CHUNK_INDEX, chunk_indexes), (Opcode.METADATA_INDEX, metadata_indexes)):
        start = len(out)
        for rec in recs:
            rec.write(rb)
        flush()
        groups.append(SummaryOffset(group_opcode=opcode, group_start=start, group_length=len(out) - start))
    summary_offset_start = len(out)
    for g in groups:
        g.write(rb)
    flush()
    # footer; its CRC covers the summary section and the footer's fields before the CRC
    summary_crc = zlib.crc32(bytes(out[summary_start:]))
    summary_crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
                             summary_crc)
    Footer(summary_start=summary_start, summary_offset_start=summary_offset_start, summary_crc=summary_crc).write(rb)
    flush()
    out.extend(MCAP0_MAGIC)
    return out
