"""An MCAP file written from whole channels at once (private; used by :mod:`gantry.io.mcap_log`).

The ``mcap`` package's ``Writer`` takes one message per Python call, which
costs more than a simulation produces its samples. Here every channel's
messages share one byte template with the values (doubles, and 5-byte varints
for the time stamps of the Foxglove messages) at fixed offsets, and the
message records (the template repeated, the per-message fields written
through strided views), their message indexes and the chunks are assembled
with numpy. Channels sampled at the same times form a :class:`ChannelGroup`
(one row of records per sample); groups at other rates (the 3-D scene) and
:class:`SparseChannel` s of individually serialized messages (log lines) are
merged into the chunks in log-time order, one slice copy per run of rows. The
other records (header, schemas, channels, chunk envelope, chunk index,
statistics, metadata, summary offsets, footer) are serialized by the
``mcap.records`` classes, so the container follows the MCAP specification
(https://mcap.dev/spec) exactly as the package writes it (the Chunk record's
envelope is packed here, to spare copies of its data): chunked, indexed,
CRCs on, summary with repeated schemas and channels.

Messages are written in log-time order; at equal times, group by group in
the given order and, within a group, channel by channel.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from typing import Mapping

import numpy as np
from mcap.opcode import Opcode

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
    """One channel and all its messages: a fixed byte template with values filled in.

    Attributes
    ----------
    topic, message_encoding : str
        Channel topic and message encoding (e.g. "protobuf").
    schema_name, schema_encoding : str
        Schema name and encoding (e.g. "gantry.Joint", "protobuf").
    schema_data : bytes
        The schema (e.g. a serialized FileDescriptorSet).
    template : bytes
        The bytes of one message with every value zero (all messages have this length).
    value_offsets : sequence of int
        Byte offset in the message of each little-endian double.
    values : ndarray, shape (n, len(value_offsets))
        Message i gets ``values[i, j]`` at ``value_offsets[j]``.
    varint_offsets : sequence of int
        Byte offset of each 5-byte varint field (protobuf integers written with a fixed width of 5
        bytes, continuation bits set on the first four: values below 2**35).
    varints : ndarray of int, shape (n, len(varint_offsets))
        Message i gets ``varints[i, j]`` at ``varint_offsets[j]``.
    """

    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    template: bytes
    value_offsets: tuple[int, ...]
    values: np.ndarray
    varint_offsets: tuple[int, ...] = ()
    varints: np.ndarray | None = None


@dataclass(frozen=True)
class ChannelGroup:
    """Channels that have one message at every time of ``log_time_ns`` (e.g. all topics at the log rate).

    Attributes
    ----------
    channels : list of BulkChannel
        Each with ``n`` rows of values.
    log_time_ns, sequence : ndarray of int, shape (n,)
        Log time (also used as publish time) and sequence number of message i of every channel.
    """

    channels: list[BulkChannel]
    log_time_ns: np.ndarray
    sequence: np.ndarray


@dataclass(frozen=True)
class SparseChannel:
    """A channel of few, individually serialized messages (e.g. log lines).

    Attributes
    ----------
    topic, message_encoding, schema_name, schema_encoding, schema_data
        As for :class:`BulkChannel`.
    log_time_ns : ndarray of int, shape (m,)
        Log (and publish) time of each message, ascending.
    messages : list of bytes
        The serialized messages.
    """

    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    log_time_ns: np.ndarray
    messages: list[bytes]


def _column(rows: np.ndarray, offset: int, dtype: str) -> np.ndarray:
    """A (possibly unaligned) strided view of one little-endian field at ``offset`` in every row of ``rows``."""
    return np.ndarray(shape=(rows.shape[0],), dtype=dtype, buffer=rows, offset=offset, strides=(rows.shape[1],))


def _progressions(offsets: tuple[int, ...]) -> list[tuple[int, int, int, int]]:
    """Split ``offsets`` into arithmetic runs: (first index, count, first offset, step)."""
    runs = []
    j = 0
    while j < len(offsets):
        step = offsets[j + 1] - offsets[j] if j + 1 < len(offsets) else 8
        k = j + 1
        while k < len(offsets) and offsets[k] - offsets[k - 1] == step:
            k += 1
        runs.append((j, k - j, offsets[j], step))
        j = k
    return runs


def _write_doubles(rows: np.ndarray, base: int, offsets: tuple[int, ...], values: np.ndarray) -> None:
    """``values[:, j]`` as little-endian doubles at ``base + offsets[j]`` of every row: one strided 2-D
    assignment per arithmetic run of offsets (the fields of a message of doubles are evenly spaced)."""
    n, block = rows.shape
    for j, count, first, step in _progressions(tuple(offsets)):
        view = np.ndarray(shape=(n, count), dtype="<f8", buffer=rows, offset=base + first, strides=(block, step))
        view[...] = values[:, j:j + count]


_VARINT5_SHIFT = np.arange(0, 35, 7, dtype=np.uint64)
_VARINT5_MORE = np.array([0x80, 0x80, 0x80, 0x80, 0], dtype=np.uint64)


def _write_varints5(rows: np.ndarray, offsets: tuple[int, ...], values: np.ndarray) -> None:
    """Write ``values[:, j]`` (< 2**35) as 5-byte protobuf varints at ``offsets[j]`` of every row."""
    v = np.asarray(values, dtype=np.uint64).reshape(rows.shape[0], len(offsets))
    if v.size and int(v.max()) >= 1 << 35:
        raise ValueError("5-byte varint fields hold values below 2**35")
    enc = ((v[:, :, None] >> _VARINT5_SHIFT) & np.uint64(0x7F)) | _VARINT5_MORE        # (n, k, 5)
    cols = (np.asarray(offsets, dtype=np.int64)[:, None] + np.arange(5)).ravel()
    rows[:, cols] = enc.reshape(rows.shape[0], -1).astype(np.uint8)


def _compress(data, compression: str):
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(data)
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.compress(data)
    return data


@dataclass
class _Rows:
    """The message records of one group, back to back: row i is ``data[start[i]:start[i] + size[i]]``;
    ``members`` lists (channel id, offset of its record in a row)."""

    data: np.ndarray
    start: np.ndarray
    size: np.ndarray
    times: np.ndarray
    members: list[tuple[int, int]]


def _header_template(channel_id: int, payload: int) -> bytes:
    head = np.zeros(1, dtype=_MESSAGE_HEADER)
    head["opcode"] = int(Opcode.MESSAGE)
    head["length"] = _MESSAGE_HEADER.itemsize + payload - 9   # the record length counts neither opcode nor length
    head["channel_id"] = channel_id
    return head.tobytes()


def _group_rows(group: ChannelGroup, first_id: int) -> _Rows:
    """Every sample's records of ``group`` (channel ids from ``first_id``): one row of fixed size per sample."""
    channels = group.channels
    n = int(np.asarray(group.log_time_ns).size)
    log_time_ns = np.asarray(group.log_time_ns, dtype=np.uint64)
    sizes = [_MESSAGE_HEADER.itemsize + len(c.template) for c in channels]
    starts = [int(x) for x in np.concatenate([[0], np.cumsum(sizes)])[:-1]]
    block = int(sum(sizes))
    template = b"".join(_header_template(first_id + i, len(c.template)) + c.template for i, c in enumerate(channels))
    rows = np.empty((n, block), dtype=np.uint8)
    rows[:] = np.frombuffer(template, dtype=np.uint8)
    sequence = np.asarray(group.sequence, dtype=np.uint32)
    for c, head in zip(channels, starts):
        _column(rows, head + 11, "<u4")[:] = sequence     # header: opcode 0, length 1, channel id 9
        _column(rows, head + 15, "<u8")[:] = log_time_ns  # log time
        _column(rows, head + 23, "<u8")[:] = log_time_ns  # publish time
        body = head + _MESSAGE_HEADER.itemsize
        _write_doubles(rows, body, c.value_offsets, np.asarray(c.values, dtype=np.float64).reshape(n, -1))
        if c.varint_offsets:
            _write_varints5(rows, tuple(body + off for off in c.varint_offsets), c.varints)
    return _Rows(data=rows.reshape(-1), start=np.arange(n, dtype=np.int64) * block,
                 size=np.full(n, block, dtype=np.int64), times=log_time_ns,
                 members=[(first_id + i, h) for i, h in enumerate(starts)])


def _sparse_rows(ch: SparseChannel, channel_id: int) -> _Rows:
    """The records of a sparse channel, one row per message."""
    times = np.asarray(ch.log_time_ns, dtype=np.uint64)
    opcode = int(Opcode.MESSAGE)
    recs = [struct.pack("<BQHIQQ", opcode, _MESSAGE_HEADER.itemsize - 9 + len(msg), channel_id, k, t, t) + bytes(msg)
            for k, (t, msg) in enumerate(zip(times.tolist(), ch.messages))]
    size = np.array([len(r) for r in recs], dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(size)])[:-1].astype(np.int64)
    return _Rows(data=np.frombuffer(b"".join(recs), dtype=np.uint8), start=start, size=size, times=times,
                 members=[(channel_id, 0)])


def mcap_bytes(groups: list[ChannelGroup], *, sparse: list[SparseChannel] = (),
               metadata: Mapping[str, Mapping[str, str]], compression: str = "zstd",
               library: str = "gantry") -> bytearray:
    """Serialize the channels of ``groups`` and ``sparse`` and ``metadata`` as MCAP, messages in log-time order.

    Parameters
    ----------
    groups : list of ChannelGroup
        Channel ids are 1, 2, ... and schema ids 1, 2, ... in order (groups first, then ``sparse``).
    sparse : list of SparseChannel, keyword-only
        Channels of individually serialized messages.
    metadata : mapping of str -> mapping of str -> str, keyword-only
        Metadata records by name.
    compression : {"zstd", "lz4", "none"}, keyword-only
        Chunk compression.
    library : str, keyword-only
        The header's library field.
    """
    from mcap.data_stream import RecordBuilder
    from mcap.records import (Channel, ChunkIndex, DataEnd, Footer, Header, Metadata, MetadataIndex, Schema,
                              Statistics, SummaryOffset)
    from mcap.writer import MCAP0_MAGIC

    out = bytearray(MCAP0_MAGIC)
    rb = RecordBuilder()

    def flush() -> None:
        out.extend(rb.end())

    Header(profile="", library=library).write(rb)
    all_channels = [c for g in groups for c in g.channels] + list(sparse)
    schemas = [Schema(id=i + 1, name=c.schema_name, encoding=c.schema_encoding, data=c.schema_data)
               for i, c in enumerate(all_channels)]
    chans = [Channel(id=i + 1, topic=c.topic, message_encoding=c.message_encoding, schema_id=i + 1, metadata={})
             for i, c in enumerate(all_channels)]
    for rec in schemas + chans:
        rec.write(rb)
    flush()

    # ---- the records of every group, then merged in log-time order (ties: group order)
    parts: list[_Rows] = []
    next_id = 1
    for g in groups:
        parts.append(_group_rows(g, next_id))
        next_id += len(g.channels)
    for ch in sparse:
        parts.append(_sparse_rows(ch, next_id))
        next_id += 1
    gid = np.concatenate([np.full(p.times.size, k, dtype=np.int64) for k, p in enumerate(parts)])
    rid = np.concatenate([np.arange(p.times.size, dtype=np.int64) for p in parts])
    times = np.concatenate([p.times for p in parts]).astype(np.uint64)
    order = np.lexsort((gid, times))
    gid, rid, times = gid[order], rid[order], times[order]
    sizes = np.concatenate([p.size for p in parts])[order]
    src_start = np.concatenate([p.start for p in parts])[order]        # where each row is in its part's data
    pos = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)     # byte offset of each row, all chunks
    total = int(pos[-1])
    # chunk k holds the rows starting in [k CHUNK_SIZE, (k + 1) CHUNK_SIZE) (at least one row per chunk)
    chunk_of = pos[:-1] // CHUNK_SIZE
    bounds = np.flatnonzero(np.diff(chunk_of)) + 1
    row_bounds = np.concatenate([[0], bounds, [gid.size]]) if gid.size else np.zeros(1, dtype=np.int64)
    # byte offset (in the concatenation of all chunks' records) of row i of part k
    row_offset = [np.empty(p.times.size, dtype=np.int64) for p in parts]
    for k in range(len(parts)):
        sel = gid == k
        row_offset[k][rid[sel]] = pos[:-1][sel]
    # runs of consecutive rows of one part: copied with one slice each
    brk = np.flatnonzero((np.diff(gid) != 0) | (np.diff(rid) != 1)) + 1 if gid.size else np.zeros(0, dtype=np.int64)
    run_starts = np.union1d(np.concatenate([[0], brk]), row_bounds[:-1]).astype(np.int64) if gid.size else brk

    chunk_indexes = []
    msg_counts = {c.id: 0 for c in chans}
    for s0, s1 in zip(row_bounds[:-1], row_bounds[1:]):
        s0, s1 = int(s0), int(s1)
        base = int(pos[s0])
        rs = run_starts[(run_starts >= s0) & (run_starts < s1)]
        if rs.size == 1:      # one run (e.g. a single group): its rows as they are, no copy
            p = parts[int(gid[s0])]
            i0, i1 = int(rid[s0]), int(rid[s1 - 1])
            records = memoryview(p.data[int(p.start[i0]):int(p.start[i1] + p.size[i1])])
        else:
            last = np.append(rs[1:], s1) - 1
            datas = [p.data for p in parts]
            pieces = [datas[g][a:b] for g, a, b in zip(gid[rs].tolist(), src_start[rs].tolist(),
                                                       (src_start[last] + sizes[last]).tolist())]
            records = memoryview(np.concatenate(pieces))
        data = _compress(records, compression)
        t0, t1 = int(times[s0:s1].min()), int(times[s0:s1].max())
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
        offsets = {}
        for k, p in enumerate(parts):
            sel = rid[s0:s1][gid[s0:s1] == k]
            if sel.size == 0:
                continue
            a, b = int(sel[0]), int(sel[-1]) + 1          # the part's rows in this chunk are consecutive
            m = b - a
            for cid, coff in p.members:
                index = np.empty(1, dtype=np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel_id", "<u2"),
                                                    ("records_length", "<u4"), ("entries", _INDEX_ENTRY, (m,))]))
                index["opcode"] = int(Opcode.MESSAGE_INDEX)
                index["length"] = 2 + 4 + 16 * m
                index["channel_id"] = cid
                index["records_length"] = 16 * m
                index["entries"]["log_time"] = p.times[a:b]
                index["entries"]["offset"] = (row_offset[k][a:b] - base + coff).astype(np.uint64)
                offsets[cid] = len(out)
                out.extend(index.tobytes())
                msg_counts[cid] += m
        chunk_indexes.append(ChunkIndex(
            message_start_time=t0, message_end_time=t1, chunk_start_offset=chunk_start, chunk_length=chunk_length,
            message_index_offsets=dict(sorted(offsets.items())), message_index_length=len(out) - index_start,
            compression="" if compression == "none" else compression, compressed_size=len(data),
            uncompressed_size=len(records)))
    n_messages = sum(msg_counts.values())
    assert total == sum(int(p.size.sum()) for p in parts)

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
    stats = Statistics(message_count=n_messages, schema_count=len(schemas), channel_count=len(chans),
                       attachment_count=0, metadata_count=len(metadata_indexes), chunk_count=len(chunk_indexes),
                       message_start_time=int(times.min()) if times.size else 0,
                       message_end_time=int(times.max()) if times.size else 0,
                       channel_message_counts=msg_counts)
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
