"""scripts/lans-log2csv on MCAP files written here by a small writer that follows the MCAP specification
(https://mcap.dev/spec): header, schemas, channels and messages directly in the data section or in
uncompressed, zstd and lz4 chunks with their message indexes, the Data End record with the data section
CRC, optionally the summary section (schemas, channels, chunk indexes, statistics) with its summary
offsets, the footer and the trailing magic. Messages carry ROS 2 CDR data, some with a std_msgs/Header.
The CSV must list every message as topic,time-ns in time order, and broken files must be refused."""

import csv
import io
import pathlib
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

import lz4.frame  # Debian: python3-lz4
import zstandard  # Debian: python3-zstandard

ROOT = pathlib.Path(__file__).resolve().parents[2]
TOOL = ROOT / "scripts" / "lans-log2csv"
MAGIC = b"\x89MCAP0\r\n"
T0 = 1_700_000_000_000_000_000

HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX = range(0x01, 0x09)
ATTACHMENT, STATISTICS, METADATA, SUMMARY_OFFSET, DATA_END = 0x09, 0x0B, 0x0C, 0x0E, 0x0F

FLOAT64 = ("std_msgs/msg/Float64", "ros2msg", b"float64 data\n")
# A ros2msg schema as rosbag2 writes it: the type's .msg text, then its dependencies after '=' lines.
# Comments and a constant come before the header, which is still the first serialised field.
STAMPED = ("lans_test/msg/Stamped", "ros2msg", b"""# A reading with its acquisition time.
uint8 KIND_RAW=0  # constants are not serialised

std_msgs/Header header  # acquisition time
float64 value
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
""")
# A schema without text (encoding ""), of a type known to start with a header.
TEMPERATURE = ("sensor_msgs/msg/Temperature", "", b"")


def u16(x):
    return struct.pack("<H", x)


def u32(x):
    return struct.pack("<I", x)


def u64(x):
    return struct.pack("<Q", x)


def string(s):
    b = s.encode("utf-8")
    return u32(len(b)) + b


def record(op, body):
    return bytes([op]) + u64(len(body)) + body


def cdr_float64(x):
    """std_msgs/msg/Float64 in CDR: little-endian encapsulation, then the double."""
    return b"\x00\x01\x00\x00" + struct.pack("<d", x)


def cdr_stamped(sec, nanosec, value, endian="<", frame="imu"):
    """lans_test/msg/Stamped (header, then a float64) in CDR of the given byte order, aligned from the
    end of the encapsulation header as CDR requires."""
    body = struct.pack(endian + "iI", sec, nanosec)
    frame_id = frame.encode() + b"\x00"
    body += struct.pack(endian + "I", len(frame_id)) + frame_id
    body += b"\x00" * (-len(body) % 8) + struct.pack(endian + "d", value)
    return (b"\x00\x01" if endian == "<" else b"\x00\x00") + b"\x00\x00" + body


class Writer:
    """Writes an MCAP file. compression None puts Schema, Channel and Message records directly in the
    data section; a string ("", "zstd", "lz4", or any other name, left uncompressed) puts them in
    chunks of `chunk_messages` messages, each followed by its Message Index records. summary adds the
    summary section (schemas, channels, chunk indexes, statistics) and its Summary Offset records.
    bad_chunk_crc corrupts that chunk's uncompressed_crc, size_error is added to every chunk's
    uncompressed_size; data_crc "bad" corrupts, 0 omits, the Data End CRC. The offsets of the chunks
    and of the Data End record are kept for the tests."""

    def __init__(self, compression=None, chunk_messages=2, summary=True, bad_chunk_crc=None, size_error=0,
                 data_crc="good"):
        self.compression, self.chunk_messages, self.summary = compression, chunk_messages, summary
        self.bad_chunk_crc, self.size_error, self.data_crc = bad_chunk_crc, size_error, data_crc
        self.out = bytearray(MAGIC + record(HEADER, string("ros2") + string("lans test writer")))
        self.schemas, self.channels, self.chunk_indexes = [], [], []
        self.chunk_offsets, self.chunk_crcs = [], []  # (stored in the chunk, of its records)
        self.pending, self.pending_messages = [], []  # the open chunk: records, (channel, time, offset)
        self.counts, self.times = {}, []
        self.attachments = self.metadata = 0

    def emit(self, rec):
        if self.compression is None:
            self.out += rec
        else:
            self.pending.append(rec)

    def schema(self, sid, name, encoding, data):
        rec = record(SCHEMA, u16(sid) + string(name) + string(encoding) + u32(len(data)) + data)
        self.schemas.append(rec)
        self.emit(rec)

    def channel(self, cid, sid, topic, encoding="cdr"):
        meta = string("offered_qos_profiles") + string("")
        rec = record(CHANNEL, u16(cid) + u16(sid) + string(topic) + string(encoding) + u32(len(meta)) + meta)
        self.channels.append(rec)
        self.emit(rec)

    def message(self, cid, log_time, data, sequence=0):
        rec = record(MESSAGE, u16(cid) + u32(sequence) + u64(log_time) + u64(log_time) + data)
        self.counts[cid] = self.counts.get(cid, 0) + 1
        self.times.append(log_time)
        if self.compression is None:
            self.out += rec
            return
        self.pending_messages.append((cid, log_time, sum(map(len, self.pending))))
        self.pending.append(rec)
        if len(self.pending_messages) == self.chunk_messages:
            self.flush()

    def attachment(self, name, data):
        """An Attachment (never inside a chunk: the open one is closed first)."""
        self.flush()
        body = u64(T0) + u64(0) + string(name) + string("text/plain") + u64(len(data)) + data
        self.out += record(ATTACHMENT, body + u32(zlib.crc32(body)))
        self.attachments += 1

    def metadata_record(self, name, key, value):
        self.flush()
        m = string(key) + string(value)
        self.out += record(METADATA, string(name) + u32(len(m)) + m)
        self.metadata += 1

    def raw(self, op, body):
        """Any record, e.g. an application extension (opcodes 0x80-0xff), in the data section."""
        self.flush()
        self.out += record(op, body)

    def compress(self, data):
        if self.compression == "zstd":
            return zstandard.ZstdCompressor().compress(data)
        if self.compression == "lz4":
            return lz4.frame.compress(data)
        return data

    def flush(self):
        """Closes the open chunk: the Chunk record, its Message Index records, its Chunk Index."""
        if not self.pending:
            return
        records = b"".join(self.pending)
        times = [t for _, t, _ in self.pending_messages]
        start, end = (min(times), max(times)) if times else (0, 0)
        crc = zlib.crc32(records)
        stored = crc ^ 0x5A5A5A5A if self.bad_chunk_crc == len(self.chunk_offsets) else crc
        data = self.compress(records)
        size = len(records) + self.size_error
        body = u64(start) + u64(end) + u64(size) + u32(stored) + string(self.compression)
        chunk = record(CHUNK, body + u64(len(data)) + data)
        offset = len(self.out)
        self.chunk_offsets.append(offset)
        self.chunk_crcs.append((stored, crc))
        self.out += chunk
        index_start, index_offsets = len(self.out), {}
        for cid in sorted({c for c, _, _ in self.pending_messages}):
            entries = b"".join(u64(t) + u64(o) for c, t, o in self.pending_messages if c == cid)
            index_offsets[cid] = len(self.out)
            self.out += record(MESSAGE_INDEX, u16(cid) + u32(len(entries)) + entries)
        offsets = b"".join(u16(c) + u64(o) for c, o in index_offsets.items())
        self.chunk_indexes.append(record(CHUNK_INDEX, u64(start) + u64(end) + u64(offset) + u64(len(chunk))
                                         + u32(len(offsets)) + offsets + u64(len(self.out) - index_start)
                                         + string(self.compression) + u64(len(data)) + u64(size)))
        self.pending, self.pending_messages = [], []

    def statistics(self):
        counts = b"".join(u16(c) + u64(n) for c, n in sorted(self.counts.items()))
        return record(STATISTICS, u64(len(self.times)) + u16(len(self.schemas)) + u32(len(self.channels))
                      + u32(self.attachments) + u32(self.metadata) + u32(len(self.chunk_offsets))
                      + u64(min(self.times, default=0)) + u64(max(self.times, default=0))
                      + u32(len(counts)) + counts)

    def write_summary(self):
        """The summary section, grouped by opcode, and its Summary Offset records."""
        groups = [(SCHEMA, self.schemas), (CHANNEL, self.channels), (CHUNK_INDEX, self.chunk_indexes),
                  (STATISTICS, [self.statistics()])]
        offsets = []
        for op, recs in groups:
            if recs:
                offsets.append((op, len(self.out), sum(map(len, recs))))
                self.out += b"".join(recs)
        summary_offset_start = len(self.out)
        for op, start, length in offsets:
            self.out += record(SUMMARY_OFFSET, bytes([op]) + u64(start) + u64(length))
        return summary_offset_start

    def finish(self):
        self.flush()
        crc = zlib.crc32(self.out)
        crc = {"good": crc, "bad": crc ^ 1, 0: 0}[self.data_crc]
        self.data_end_offset = len(self.out)
        self.out += record(DATA_END, u32(crc))
        summary_start = summary_offset_start = 0
        if self.summary:
            summary_start = len(self.out)
            summary_offset_start = self.write_summary()
        fields = u64(summary_start) + u64(summary_offset_start)
        # summary_crc: from the summary's start through the footer's fields before it.
        summary_crc = zlib.crc32(bytes(self.out[summary_start:]) + bytes([FOOTER]) + u64(20) + fields) \
            if self.summary else 0
        self.footer_offset = len(self.out)
        self.out += record(FOOTER, fields + u32(summary_crc)) + MAGIC
        return bytes(self.out)


def run(*args):
    return subprocess.run([sys.executable, "-B", str(TOOL), *map(str, args)], capture_output=True, text=True)


def rows_of(text):
    r = list(csv.reader(io.StringIO(text)))
    return r[0], [(name, int(t)) for name, t in r[1:]]


# Log times of two topics, not in time order across chunks (a recorder's threads), one tie.
MESSAGES = [("/imu", T0 + 10_000_000), ("/joint_states", T0 + 4_000_000), ("/imu", T0 + 2_000_000),
            ("/imu", T0 + 20_000_001), ("/joint_states", T0 + 30_000_000), ("/imu", T0 + 30_000_000),
            ("/joint_states", T0 + 5)]


def expected_rows(messages):
    return sorted(messages, key=lambda r: r[1])


def float64_bag(messages=MESSAGES, **options):
    """An MCAP file of Float64 messages on the topics of `messages`; channels are defined where a topic
    first appears (inside a chunk when chunked). Returns the Writer, finished."""
    w = Writer(**options)
    w.schema(1, *FLOAT64)
    ids = {}
    for i, (topic, t) in enumerate(messages):
        if topic not in ids:
            ids[topic] = len(ids) + 1
            w.channel(ids[topic], 1, topic)
        w.message(ids[topic], t, cdr_float64(i), sequence=i)
    w.data = w.finish()
    return w


class McapTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, data):
        path = self.dir / name
        path.write_bytes(data)
        return path

    def assert_converts(self, path, expected, *args):
        p = run(path, *args)
        self.assertEqual(p.returncode, 0, p.stderr)
        header, rows = rows_of(p.stdout)
        self.assertEqual(header, ["channel", "timestamp_ns"])
        self.assertEqual(rows, expected)

    def assert_refused(self, path, *texts, args=()):
        """Exit status 2, the file and every text named on stderr, and no CSV written."""
        out = self.dir / "refused.csv"
        p = run(path, out, *args)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn(str(path), p.stderr)
        for text in texts:
            self.assertIn(text, p.stderr)
        self.assertFalse(out.exists())
        return p.stderr


class Reading(McapTest):
    def test_chunks_uncompressed_zstd_lz4_with_summary(self):
        # The frame magics show that the chunks really are compressed the way the test says.
        for compression, frame_magic in [("", None), ("zstd", b"\x28\xb5\x2f\xfd"), ("lz4", b"\x04\x22\x4d\x18")]:
            with self.subTest(compression=compression):
                w = float64_bag(compression=compression, chunk_messages=3)
                self.assertEqual(len(w.chunk_offsets), 3)
                for offset in w.chunk_offsets:
                    if frame_magic:
                        self.assertIn(frame_magic, w.data[offset:offset + 200])
                path = self.write(f"c{compression}.mcap", w.data)
                self.assert_converts(path, expected_rows(MESSAGES))

    def test_chunks_without_summary(self):
        for compression in ["", "zstd", "lz4"]:
            with self.subTest(compression=compression):
                w = float64_bag(compression=compression, summary=False)
                self.assertEqual(w.data[w.footer_offset + 9:w.footer_offset + 25], bytes(16))  # no summary
                self.assert_converts(self.write("nosummary.mcap", w.data), expected_rows(MESSAGES))

    def test_unchunked_messages_with_and_without_summary(self):
        for summary in [True, False]:
            with self.subTest(summary=summary):
                w = float64_bag(compression=None, summary=summary)
                self.assertEqual(w.chunk_offsets, [])
                self.assert_converts(self.write("flat.mcap", w.data), expected_rows(MESSAGES))

    def test_attachments_metadata_and_extension_records_are_skipped(self):
        w = Writer(compression="zstd")
        w.schema(1, *FLOAT64)
        w.channel(1, 1, "/imu")
        w.message(1, T0 + 3, cdr_float64(1.0))
        w.attachment("calibration.yaml", b"camera: {fx: 500}\n" * 100)
        w.metadata_record("robot", "robot_id", "hc-1")
        w.raw(0x80, b"application data")
        w.message(1, T0 + 1, cdr_float64(2.0))
        self.assert_converts(self.write("extra.mcap", w.finish()), [("/imu", T0 + 1), ("/imu", T0 + 3)])

    def test_data_section_crc_zero_is_not_checked(self):
        w = float64_bag(compression="lz4", data_crc=0)
        self.assert_converts(self.write("nocrc.mcap", w.data), expected_rows(MESSAGES))

    def test_channels_defined_in_the_data_section_serve_later_chunks(self):
        w = Writer(compression="")
        w.compression = None  # schema and channel directly in the data section...
        w.schema(1, *FLOAT64)
        w.channel(5, 1, "/odom")
        w.compression = "lz4"  # ...then messages in a chunk
        w.message(5, T0 + 7, cdr_float64(0.0))
        self.assert_converts(self.write("split.mcap", w.finish()), [("/odom", T0 + 7)])

    def test_rosbag2_directory_with_two_mcap_files_and_topic_filter(self):
        bag = self.dir / "run"
        bag.mkdir()
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: 5\n"
                                           "  storage_identifier: mcap\n  relative_file_paths:\n"
                                           "    - run_0.mcap\n    - run_1.mcap\n")
        (bag / "run_0.mcap").write_bytes(float64_bag(MESSAGES[:4], compression="zstd").data)
        (bag / "run_1.mcap").write_bytes(float64_bag(MESSAGES[4:], compression="zstd").data)
        out = self.dir / "log.csv"
        p = run(bag, out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(rows_of(out.read_text())[1], expected_rows(MESSAGES))
        self.assertIn(f"{len(MESSAGES)} messages on 2 topics", p.stderr)
        self.assert_converts(bag, [r for r in expected_rows(MESSAGES) if r[0] == "/imu"], "--topics", "/imu*")
        self.assert_converts(bag, [r for r in expected_rows(MESSAGES) if r[0] == "/joint_states"],
                             "--topics", "/nothing, /joint_*")
        # Without metadata.yaml the .mcap files are enough.
        (bag / "metadata.yaml").unlink()
        self.assert_converts(bag, expected_rows(MESSAGES))

    def test_directory_storage_choice(self):
        bag = self.dir / "mixed"
        bag.mkdir()
        (bag / "run_0.mcap").write_bytes(float64_bag(MESSAGES[:2]).data)
        (bag / "old.db3").write_bytes(b"")
        self.assert_refused(bag, "both .mcap and .db3 files")
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  storage_identifier: mcap\n")
        self.assert_converts(bag, expected_rows(MESSAGES[:2]))
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  storage_identifier: 'rosbag_v2'\n")
        self.assert_refused(bag, "storage_identifier 'rosbag_v2'")
        empty = self.dir / "empty"
        empty.mkdir()
        (empty / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  storage_identifier: mcap\n")
        self.assert_refused(empty, "without .mcap files")


class HeaderStamps(McapTest):
    def header_bag(self, **options):
        """Three topics with std_msgs/Header stamps that differ from (and order unlike) the log times:
        /a little-endian and /b big-endian with the ros2msg schema, /temp with a textless known type."""
        w = Writer(**options)
        w.schema(1, *STAMPED)
        w.schema(2, *TEMPERATURE)
        w.channel(1, 1, "/a")
        w.channel(2, 1, "/b")
        w.channel(3, 2, "/temp")
        stamps = []
        for i, (cid, topic, endian) in enumerate([(1, "/a", "<"), (2, "/b", ">"), (3, "/temp", "<")] * 2):
            sec, nanosec = 1_700_000_100 - 7 * i, 999_999_999 - i
            w.message(cid, T0 + i, cdr_stamped(sec, nanosec, 0.5 * i, endian))
            stamps.append((topic, sec * 10**9 + nanosec))
        return w.finish(), stamps

    def test_header_stamp_little_and_big_endian(self):
        for compression in [None, "zstd"]:
            with self.subTest(compression=compression):
                data, stamps = self.header_bag(compression=compression)
                path = self.write("stamped.mcap", data)
                self.assert_converts(path, expected_rows(stamps), "--stamp", "header")
                # The default is the log time, not the stamp.
                log_times = [(topic, T0 + i) for i, (topic, _) in enumerate(stamps)]
                self.assert_converts(path, log_times)
                self.assert_converts(path, log_times, "--stamp", "receive")

    def test_header_stamp_refused_for_a_message_without_header(self):
        w = Writer(compression="lz4")
        w.schema(1, *STAMPED)
        w.schema(2, *FLOAT64)
        w.schema(3, "std_msgs/msg/Float32", "", b"")
        w.channel(1, 1, "/a")
        w.channel(2, 2, "/voltage")
        w.channel(3, 3, "/current")
        w.channel(4, 1, "/json", encoding="json")
        w.message(1, T0, cdr_stamped(1_700_000_000, 5, 1.0))
        w.message(2, T0 + 1, cdr_float64(12.0))
        w.message(3, T0 + 2, b"\x00\x01\x00\x00" + struct.pack("<f", 0.5))
        w.message(4, T0 + 3, b'{"header": {}}')
        path = self.write("mixed.mcap", w.finish())
        self.assert_refused(path, "topic /voltage", "no header stamp",
                            "first field of its ros2msg schema std_msgs/msg/Float64 is of type float64",
                            args=("--stamp", "header"))
        self.assert_refused(path, "topic /current", "not among the types known to start with a std_msgs/Header",
                            args=("--stamp", "header", "--topics", "/a,/current"))
        self.assert_refused(path, "topic /json", "message encoding is 'json', not 'cdr'",
                            args=("--stamp", "header", "--topics", "/a,/json"))
        # A topic left out by --topics is not decoded.
        self.assert_converts(path, [("/a", 1_700_000_000 * 10**9 + 5)], "--stamp", "header", "--topics", "/a")

    def test_header_stamp_refuses_other_encapsulations_and_short_messages(self):
        w = Writer(compression="")
        w.schema(1, *STAMPED)
        w.channel(1, 1, "/xcdr2")
        w.message(1, T0, b"\x00\x07\x00\x00" + cdr_stamped(1, 2, 3.0)[4:])
        path = self.write("xcdr2.mcap", w.finish())
        self.assert_refused(path, "topic /xcdr2", "CDR encapsulation 0x0007", args=("--stamp", "header"))
        w = Writer(compression="")
        w.schema(1, *STAMPED)
        w.channel(1, 1, "/short")
        w.message(1, T0, b"\x00\x01\x00\x00\x01\x00")
        self.assert_refused(self.write("short.mcap", w.finish()), "topic /short", "6-byte message is too short",
                            args=("--stamp", "header"))

    def test_header_stamp_is_mcap_only(self):
        path = self.write("run.db3", b"")
        self.assert_refused(path, "--stamp header reads MCAP files only", args=("--stamp", "header"))


class Refusals(McapTest):
    def test_truncated_file_at_several_cut_points(self):
        w = float64_bag(compression="zstd", chunk_messages=3)
        data = w.data
        cuts = {"inside the leading magic": 5, "inside the Header record": 20,
                "inside the first chunk": w.chunk_offsets[0] + 40,
                "inside a record header": w.chunk_offsets[1] + 4,
                "before the Data End record": w.data_end_offset,
                "after the Data End record": w.data_end_offset + 13,
                "inside the summary": w.data_end_offset + 13 + 20,
                "inside the Footer": w.footer_offset + 15,
                "before the trailing magic": len(data) - 8, "inside the trailing magic": len(data) - 3}
        details = {"inside the leading magic": "inside the leading magic",
                   "inside the Header record": "Header record at byte 8",
                   "inside the first chunk": f"Chunk record at byte {w.chunk_offsets[0]}",
                   "inside a record header": f"inside the record header at byte {w.chunk_offsets[1]}",
                   "before the Data End record": "without a Footer record",
                   "after the Data End record": "without a Footer record",
                   "inside the summary": f"Schema record at byte {w.data_end_offset + 13}",
                   "inside the Footer": f"Footer record at byte {w.footer_offset}",
                   "before the trailing magic": "without the trailing magic",
                   "inside the trailing magic": "inside the trailing magic"}
        for where, cut in cuts.items():
            with self.subTest(where=where, cut=cut):
                path = self.write("cut.mcap", data[:cut])
                self.assert_refused(path, "truncated MCAP file", details[where])

    def test_bad_chunk_crc(self):
        for compression in ["", "zstd", "lz4"]:
            with self.subTest(compression=compression):
                w = float64_bag(compression=compression, bad_chunk_crc=1)
                stored, actual = w.chunk_crcs[1]
                self.assertNotEqual(stored, actual)
                self.assert_refused(self.write("crc.mcap", w.data), "CRC32 mismatch",
                                    f"Chunk record at byte {w.chunk_offsets[1]}",
                                    f"expected 0x{stored:08x}", f"got 0x{actual:08x}")

    def test_chunk_uncompressed_size_mismatch(self):
        for compression in ["", "zstd"]:
            with self.subTest(compression=compression):
                w = float64_bag(compression=compression, size_error=-3)
                self.assert_refused(self.write("size.mcap", w.data), f"Chunk record at byte {w.chunk_offsets[0]}",
                                    "uncompressed, the chunk says")

    def test_first_record_not_a_header(self):
        data = float64_bag(compression="").data
        header_end = 8 + 9 + int.from_bytes(data[9:17], "little")
        self.assert_refused(self.write("noheader.mcap", MAGIC + data[header_end:]), "the first record (byte 8)",
                            "not the Header")

    def test_bad_data_section_crc(self):
        w = float64_bag(compression=None, data_crc="bad")
        self.assert_refused(self.write("datacrc.mcap", w.data), "data section CRC32 mismatch",
                            f"Data End record at byte {w.data_end_offset}")

    def test_bad_magic(self):
        data = float64_bag(compression="lz4").data
        self.assert_refused(self.write("lead.mcap", b"\x89MCAP1\r\n" + data[8:]), "not an MCAP file",
                            "bad leading magic")
        self.assert_refused(self.write("trail.mcap", data[:-8] + b"\x89MCAX0\r\n"), "bad trailing magic")
        self.assert_refused(self.write("text.mcap", b"topic,time\n/imu,1\n"), "bad leading magic")
        self.assert_refused(self.write("tail.mcap", data + b"\x00\x00"), "2 bytes after the trailing magic")

    def test_unknown_compression(self):
        w = float64_bag(compression="brotli")
        self.assert_refused(self.write("brotli.mcap", w.data), "unknown compression 'brotli'",
                            f"Chunk record at byte {w.chunk_offsets[0]}")

    def test_corrupt_compressed_data(self):
        for compression, text in [("zstd", "corrupt zstd data"), ("lz4", "corrupt lz4 frame data")]:
            with self.subTest(compression=compression):
                w = float64_bag(compression=compression)
                data = bytearray(w.data)
                # The chunk's compressed records start after its fixed fields and compression name.
                start = w.chunk_offsets[0] + 9 + 8 + 8 + 8 + 4 + 4 + len(compression) + 8
                data[start:start + 4] = b"\xff\xff\xff\xff"  # the frame magic
                self.assert_refused(self.write("corrupt.mcap", bytes(data)), text)

    def test_unknown_channel_id(self):
        w = Writer(compression="zstd")
        w.schema(1, *FLOAT64)
        w.channel(1, 1, "/imu")
        w.message(1, T0, cdr_float64(1.0))
        w.message(9, T0 + 1, cdr_float64(2.0))
        self.assert_refused(self.write("nochannel.mcap", w.finish()), "channel id 9",
                            "no Channel record before it defines")
        w = Writer(compression=None)
        w.message(3, T0, cdr_float64(1.0))
        self.assert_refused(self.write("nochannel_flat.mcap", w.finish()), "channel id 3",
                            "no Channel record before it defines")

    def test_channel_redefined_differently(self):
        w = Writer(compression="")
        w.schema(1, *FLOAT64)
        w.channel(1, 1, "/imu")
        w.channel(1, 1, "/gps")
        w.message(1, T0, cdr_float64(1.0))
        self.assert_refused(self.write("redefined.mcap", w.finish()), "redefines channel id 1")

    def test_record_fields_running_past_the_record(self):
        w = Writer(compression=None)
        w.raw(CHANNEL, u16(1) + u16(0) + u32(1000) + b"/imu")  # a topic length beyond the record
        self.assert_refused(self.write("short_field.mcap", w.finish()), "the Channel record at byte",
                            "its fields run past the end of the record")


if __name__ == "__main__":
    unittest.main()
