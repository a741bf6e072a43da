"""MCAP reader for lans-log2csv: every message of an MCAP file, read front to back.

Written from the MCAP specification (https://mcap.dev/spec). A file is

    <magic><Header><data section>[<summary section>][<summary offset section>]<Footer><magic>

with magic b"\\x89MCAP0\\r\\n" and every record `opcode u8, body length u64, body`, little-endian,
strings and byte fields length-prefixed. Only the data section is interpreted, in order, so files with
and without a summary section read the same. It holds Schema, Channel and Message records directly or
inside Chunk records (uncompressed, zstd or lz4 frame), and ends with a Data End record; the records
after it (summary, summary offsets) are skipped up to the Footer, which must be followed by the trailing
magic and nothing else. A Footer reached in the data section also ends it (no Data End, no CRC).

Checked: both magics; that no record runs past the end of the file (a truncated file); each chunk's
uncompressed CRC32 when nonzero; the Data End's data_section_crc when nonzero (CRC32 of every byte
before the Data End record, the leading magic included, as MCAP's writers compute it); the compression
name; that every message's channel id was defined by an earlier Channel record (in the data section or
in an earlier chunk, or earlier in the same chunk). Any failure raises BadInput naming the file, the
byte offset and what is wrong. Attachments, metadata, message indexes and unknown opcodes are skipped.

header_stamp() decodes a ROS 2 message's std_msgs/Header stamp; see its docstring for which qualify.
"""

import dataclasses
import functools
import os
import re
import struct
import zlib

MAGIC = b"\x89MCAP0\r\n"

HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX = range(0x01, 0x09)
ATTACHMENT, ATTACHMENT_INDEX, STATISTICS, METADATA, METADATA_INDEX, SUMMARY_OFFSET, DATA_END = range(0x09, 0x10)
NAMES = {HEADER: "Header", FOOTER: "Footer", SCHEMA: "Schema", CHANNEL: "Channel", MESSAGE: "Message",
         CHUNK: "Chunk", MESSAGE_INDEX: "Message Index", CHUNK_INDEX: "Chunk Index", ATTACHMENT: "Attachment",
         ATTACHMENT_INDEX: "Attachment Index", STATISTICS: "Statistics", METADATA: "Metadata",
         METADATA_INDEX: "Metadata Index", SUMMARY_OFFSET: "Summary Offset", DATA_END: "Data End"}
# Records whose body is interpreted; the others are read past in blocks (an attachment may be large).
_READ = {HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, DATA_END}
_FOOTER_SIZE = 8 + 8 + 4  # summary_start, summary_offset_start, summary_crc; the Footer is never extended
_BLOCK = 1 << 20


class BadInput(Exception):
    """An input that cannot be read, named with the reason (lans-log2csv exits with status 2)."""


@dataclasses.dataclass(frozen=True)
class Schema:
    id: int
    name: str
    encoding: str
    data: bytes


@dataclasses.dataclass(frozen=True)
class Channel:
    id: int
    schema_id: int
    topic: str
    message_encoding: str


@dataclasses.dataclass(frozen=True)
class Message:
    """One Message record with the Channel (and Schema, None if absent) in force when it was read."""
    channel: Channel
    schema: Schema
    sequence: int
    log_time: int
    publish_time: int
    data: bytes


def opname(op):
    return NAMES.get(op, f"opcode 0x{op:02x}")


class _Short(Exception):
    """A field runs past the end of the bytes it is read from."""


class _Fields:
    """The little-endian fields of one record body, read in order."""

    def __init__(self, buf):
        self.buf, self.pos = buf, 0

    def take(self, n):
        if self.pos + n > len(self.buf):
            raise _Short()
        out = self.buf[self.pos:self.pos + n]
        self.pos += n
        return out

    def uint(self, size):
        return int.from_bytes(self.take(size), "little")

    def string(self):
        return self.take(self.uint(4)).decode("utf-8")

    def rest(self):
        return self.take(len(self.buf) - self.pos)


def _parse(path, what, parse, body):
    """parse(_Fields(body)), with short or non-UTF-8 fields reported as BadInput naming `what`."""
    try:
        return parse(_Fields(body))
    except _Short:
        raise BadInput(f"{path}: {what} ({len(body)} bytes): its fields run past the end of the record") from None
    except UnicodeDecodeError:
        raise BadInput(f"{path}: {what}: a string is not valid UTF-8") from None


def _schema(r):
    return Schema(r.uint(2), r.string(), r.string(), bytes(r.take(r.uint(4))))


def _channel(r):
    cid, schema_id, topic, encoding = r.uint(2), r.uint(2), r.string(), r.string()
    r.take(r.uint(4))  # metadata map: not needed, but it must fit in the record
    return Channel(cid, schema_id, topic, encoding)


def _message(r):
    return r.uint(2), r.uint(4), r.uint(8), r.uint(8), bytes(r.rest())


def _chunk(r):
    r.take(16)  # message_start_time, message_end_time: the messages carry their own times
    size, crc, compression = r.uint(8), r.uint(4), r.string()
    return size, crc, compression, r.take(r.uint(8))


class _Source:
    """Sequential reads of an open MCAP file, with the running CRC32 of every byte read."""

    def __init__(self, f, path):
        self.f, self.path = f, path
        self.size = os.fstat(f.fileno()).st_size
        self.pos = self.crc = 0

    def truncated(self, detail):
        return BadInput(f"{self.path}: truncated MCAP file ({self.size} bytes): {detail}")

    def read(self, n):
        data = self.f.read(n)
        if len(data) != n:
            raise self.truncated(f"it ends at byte {self.pos + len(data)} inside a read of {n} bytes at {self.pos}")
        self.crc = zlib.crc32(data, self.crc)
        self.pos += n
        return data

    def skip(self, n):
        while n:
            n -= len(self.read(min(n, _BLOCK)))

    def record(self):
        """(offset, opcode, body) of the next record; body is None for records that are only skipped."""
        off = self.pos
        if off == self.size:
            raise self.truncated(f"it ends at byte {off} without a Footer record and the trailing magic")
        if self.size - off < 9:
            raise self.truncated(f"it ends at byte {self.size} inside the record header at byte {off}")
        head = self.read(9)
        op, n = head[0], int.from_bytes(head[1:], "little")
        if n > self.size - self.pos:
            raise self.truncated(f"the {opname(op)} record at byte {off} has a {n}-byte body, but only "
                                 f"{self.size - self.pos} bytes follow its header")
        if op in _READ:
            return off, op, self.read(n)
        self.skip(n)
        return off, op, None

    def magic(self, which):
        got = self.f.read(len(MAGIC))
        self.crc = zlib.crc32(got, self.crc)
        self.pos += len(got)
        if got != MAGIC:
            if MAGIC.startswith(got) and self.pos == self.size:
                where = "inside" if got else "without"
                raise self.truncated(f"it ends at byte {self.pos} {where} the {which} magic")
            raise BadInput(f"{self.path}: not an MCAP file: bad {which} magic {got!r} (expected {MAGIC!r})")


class _Reader:
    """The Schema and Channel records read so far in one file, and the messages they give."""

    def __init__(self, path):
        self.path = path
        self.schemas, self.channels = {}, {}

    def records(self, op, body, where):
        """The Messages of one data-section or chunk record (Schema and Channel records are kept)."""
        if op == SCHEMA:
            s = _parse(self.path, f"the Schema record {where}", _schema, body)
            if s.id != 0:  # the specification: a Schema with id 0 is invalid and ignored
                self.schemas[s.id] = s
        elif op == CHANNEL:
            self.define(_parse(self.path, f"the Channel record {where}", _channel, body), where)
        elif op == MESSAGE:
            yield self.message(_parse(self.path, f"the Message record {where}", _message, body), where)
        elif op == CHUNK:
            yield from self.chunk(body, where)

    def define(self, c, where):
        old = self.channels.get(c.id)
        if old is not None and old != c:
            raise BadInput(f"{self.path}: the Channel record {where} redefines channel id {c.id} "
                           f"(topic {old.topic!r}, then {c.topic!r}); records sharing an id must be identical")
        self.channels[c.id] = c

    def message(self, fields, where):
        cid, sequence, log_time, publish_time, data = fields
        c = self.channels.get(cid)
        if c is None:
            raise BadInput(f"{self.path}: the Message record {where} is on channel id {cid}, "
                           "which no Channel record before it defines")
        return Message(c, self.schemas.get(c.schema_id), sequence, log_time, publish_time, data)

    def chunk(self, body, where):
        size, crc, compression, compressed = _parse(self.path, f"the Chunk record {where}", _chunk, body)
        records = _decompress(self.path, where, compression, compressed, size)
        if len(records) != size:
            raise BadInput(f"{self.path}: the Chunk record {where}: its records are {len(records)} bytes "
                           f"uncompressed, the chunk says {size}")
        got = zlib.crc32(records)
        if crc and got != crc:
            raise BadInput(f"{self.path}: the Chunk record {where}: CRC32 mismatch of the uncompressed records: "
                           f"expected 0x{crc:08x} (the chunk's uncompressed_crc), got 0x{got:08x}")
        pos = 0
        while pos < len(records):
            inner = f"at byte {pos} of the records of the chunk {where}"
            if len(records) - pos < 9:
                raise BadInput(f"{self.path}: a record header {inner} runs past their end")
            op, n = records[pos], int.from_bytes(records[pos + 1:pos + 9], "little")
            if n > len(records) - pos - 9:
                raise BadInput(f"{self.path}: the {opname(op)} record {inner} ({n} bytes) runs past their end")
            yield from self.records(op, records[pos + 9:pos + 9 + n], inner)
            pos += 9 + n


def _decompress(path, where, compression, data, size):
    """The chunk's records, uncompressed: MCAP's "" (none), "zstd" and "lz4" (the LZ4 frame format)."""
    if compression == "":
        return bytes(data)
    if compression == "zstd":
        try:
            import zstandard  # Debian: python3-zstandard
        except ImportError:
            raise BadInput(f"{path}: reading zstd chunks needs the zstandard module "
                           "(apt-get install python3-zstandard)") from None
        try:
            # max_output_size: a zstd frame need not record its content size; the chunk does.
            return zstandard.ZstdDecompressor().decompress(data, max_output_size=max(size, 1))
        except zstandard.ZstdError as e:
            raise BadInput(f"{path}: the Chunk record {where}: corrupt zstd data: {e}") from None
    if compression == "lz4":
        try:
            import lz4.frame  # Debian: python3-lz4
        except ImportError:
            raise BadInput(f"{path}: reading lz4 chunks needs the lz4 module (apt-get install python3-lz4)") from None
        try:
            return lz4.frame.decompress(bytes(data))
        except RuntimeError as e:
            raise BadInput(f"{path}: the Chunk record {where}: corrupt lz4 frame data: {e}") from None
    raise BadInput(f"{path}: the Chunk record {where}: unknown compression {compression!r} "
                   "(MCAP chunks are '' (none), 'zstd' or 'lz4')")


def messages(path):
    """Every Message of the MCAP file at `path`, in file order; BadInput if the file is not valid MCAP.

    Messages are yielded as they are read; the end of the file (Data End CRC, Footer, trailing magic) is
    checked after the last one, so a caller must consume the whole iterator before trusting what it got.
    """
    with open(path, "rb") as f:
        src = _Source(f, path)
        src.magic("leading")
        off, op, _ = src.record()
        if op != HEADER:
            raise BadInput(f"{path}: the first record (byte {off}) is a {opname(op)}, not the Header")
        reader = _Reader(path)
        while True:
            crc_before = src.crc
            off, op, body = src.record()
            if op == DATA_END:
                _check_data_crc(path, off, body, crc_before)
                break
            if op == FOOTER:
                break
            yield from reader.records(op, body, f"at byte {off}")
        while op != FOOTER:  # the summary and summary offset sections
            off, op, body = src.record()
        if len(body) != _FOOTER_SIZE:
            raise BadInput(f"{path}: the Footer record at byte {off} has {len(body)} bytes, not {_FOOTER_SIZE}")
        src.magic("trailing")
        if src.pos != src.size:
            raise BadInput(f"{path}: {src.size - src.pos} bytes after the trailing magic (byte {src.pos})")


def _check_data_crc(path, off, body, got):
    expected = _parse(path, f"the Data End record at byte {off}", lambda r: r.uint(4), body)
    if expected and expected != got:
        raise BadInput(f"{path}: data section CRC32 mismatch (Data End record at byte {off}): "
                       f"expected 0x{expected:08x}, got 0x{got:08x}")


# Types whose first field is a std_msgs/Header, for schemas that carry no ros2msg text to read it from.
HEADER_TYPES = frozenset(
    [f"sensor_msgs/msg/{t}" for t in (
        "BatteryState", "CameraInfo", "CompressedImage", "FluidPressure", "Illuminance", "Image", "Imu",
        "JointState", "Joy", "LaserScan", "MagneticField", "MultiDOFJointState", "MultiEchoLaserScan",
        "NavSatFix", "PointCloud", "PointCloud2", "Range", "RelativeHumidity", "Temperature", "TimeReference")]
    + [f"geometry_msgs/msg/{t}" for t in (
        "AccelStamped", "AccelWithCovarianceStamped", "InertiaStamped", "PointStamped", "PolygonInstanceStamped",
        "PolygonStamped", "PoseArray", "PoseStamped", "PoseWithCovarianceStamped", "QuaternionStamped",
        "TransformStamped", "TwistStamped", "TwistWithCovarianceStamped", "Vector3Stamped", "VelocityStamped",
        "WrenchStamped")]
    + [f"nav_msgs/msg/{t}" for t in ("GridCells", "OccupancyGrid", "Odometry", "Path")])
_HEADER_FIELD_TYPES = ("std_msgs/Header", "std_msgs/msg/Header")
_CONSTANT = re.compile(r"\S+\s+\w+\s*=")  # `TYPE NAME=VALUE` declares a constant, which is not serialised
_CDR_ENDIAN = {0x0000: ">", 0x0001: "<"}  # CDR_BE, CDR_LE: the plain (XCDR1) CDR of ROS 2's middleware


def first_field_type(text):
    """The type of the first field of a ros2msg schema (None if none): comments and constants are skipped,
    and only the top-level message counts (its dependencies follow a line of '=')."""
    for line in text.splitlines():
        if line.startswith("=="):
            return None
        line = line.split("#", 1)[0].strip()
        if line and not _CONSTANT.match(line):
            return line.split()[0]
    return None


@functools.lru_cache(maxsize=None)
def header_refusal(message_encoding, schema):
    """None when messages of this encoding and schema start with a std_msgs/Header, else why not."""
    if message_encoding != "cdr":
        return f"its message encoding is {message_encoding!r}, not 'cdr'"
    if schema is None:
        return "its channel has no schema"
    if schema.encoding == "ros2msg" and schema.data:
        first = first_field_type(schema.data.decode("utf-8", "replace"))
        if first in _HEADER_FIELD_TYPES:
            return None
        return f"the first field of its ros2msg schema {schema.name} is of type {first}, not std_msgs/Header"
    if schema.name in HEADER_TYPES:
        return None
    return (f"its schema {schema.name!r} (encoding {schema.encoding!r}) has no ros2msg text and is not "
            "among the types known to start with a std_msgs/Header")


def header_stamp(path, message):
    """The std_msgs/Header stamp of a ROS 2 message in integer ns; BadInput naming the topic otherwise.

    A message qualifies when its channel's message encoding is `cdr` and either its schema is `ros2msg`
    text whose first field (comments and constants skipped) has type `std_msgs/Header` (or
    `std_msgs/msg/Header`), or its schema carries no ros2msg text and its name is in HEADER_TYPES (common
    sensor_msgs, geometry_msgs and nav_msgs types that start with a header). The data is then a 4-byte
    CDR encapsulation header, 0x0000 big-endian or 0x0001 little-endian, followed by
    builtin_interfaces/Time: sec int32, nanosec uint32 (< 10^9) in that byte order.
    """
    topic = message.channel.topic
    why = header_refusal(message.channel.message_encoding, message.schema)
    if why is not None:
        raise BadInput(f"{path}: topic {topic}: no header stamp to read: {why}")
    data = message.data
    if len(data) < 12:
        raise BadInput(f"{path}: topic {topic}: a {len(data)}-byte message is too short for a CDR header stamp")
    kind = int.from_bytes(data[:2], "big")
    if kind not in _CDR_ENDIAN:
        raise BadInput(f"{path}: topic {topic}: CDR encapsulation 0x{kind:04x} is not plain CDR "
                       "(0x0000 big-endian, 0x0001 little-endian)")
    sec, nanosec = struct.unpack(_CDR_ENDIAN[kind] + "iI", data[4:12])
    if nanosec >= 10**9:
        raise BadInput(f"{path}: topic {topic}: header stamp nanosec = {nanosec} is not below 10^9")
    return sec * 10**9 + nanosec
