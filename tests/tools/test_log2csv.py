"""scripts/lans-log2csv on bags written here in the real formats: a rosbag2 SQLite file (the schema of
rosbag2_storage_default_plugins, CDR-serialised std_msgs messages) and a ROS 1 bag written by rosbag.Bag
with std_msgs messages. The CSV must list every message as topic,receive-time-ns in time order."""

import csv
import io
import os
import pathlib
import sqlite3
import struct
import subprocess
import sys
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TOOL = ROOT / "scripts" / "lans-log2csv"

# rosbag2's SQLite storage (Humble): the tables the recorder creates.
SCHEMA = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
                      data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
"""
QOS = ("- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 9223372036\n"
       "    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: 1\n"
       "  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n"
       "  avoid_ros_namespace_conventions: false")
T0 = 1_700_000_000_000_000_000


def cdr_float64(x):
    """A std_msgs/msg/Float64 as rosbag2 stores it: CDR little-endian encapsulation, then the double."""
    return b"\x00\x01\x00\x00" + struct.pack("<d", x)


def run(*args):
    return subprocess.run([sys.executable, "-B", str(TOOL), *map(str, args)], capture_output=True, text=True)


def rows_of(text):
    r = list(csv.reader(io.StringIO(text)))
    return r[0], [(name, int(t)) for name, t in r[1:]]


def write_db3(path, messages, topics=(("/imu", "std_msgs/msg/Float64"), ("/joint_states", "std_msgs/msg/Float64"))):
    con = sqlite3.connect(path)
    con.executescript(SCHEMA)
    con.execute("INSERT INTO schema VALUES (3, 'humble')")
    for i, (name, typ) in enumerate(topics, start=1):
        con.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', ?)", (i, name, typ, QOS))
    ids = {name: i for i, (name, _) in enumerate(topics, start=1)}
    for name, stamp, value in messages:
        con.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                    (ids[name], stamp, cdr_float64(value)))
    con.commit()
    con.close()


class Rosbag2(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)
        # Inserted out of time order (two recorder threads): the CSV must come out sorted.
        self.messages = [("/imu", T0 + 10_000_000, 0.1), ("/joint_states", T0 + 4_000_000, 1.0),
                         ("/imu", T0 + 2_000_000, 0.2), ("/imu", T0 + 20_000_001, 0.3),
                         ("/joint_states", T0 + 30_000_000, 1.5)]
        self.expected = sorted([(n, t) for n, t, _ in self.messages], key=lambda r: r[1])

    def tearDown(self):
        self.tmp.cleanup()

    def test_db3_file_to_stdout(self):
        bag = self.dir / "run_0.db3"
        write_db3(bag, self.messages)
        before = bag.read_bytes()
        p = run(bag)
        self.assertEqual(p.returncode, 0, p.stderr)
        header, rows = rows_of(p.stdout)
        self.assertEqual(header, ["channel", "timestamp_ns"])
        self.assertEqual(rows, self.expected)
        self.assertEqual(bag.read_bytes(), before, "the bag was modified")
        self.assertEqual(sorted(os.listdir(self.dir)), ["run_0.db3"], "files were created beside the bag")

    def test_bag_directory_with_split_files_and_topic_filter(self):
        bag = self.dir / "run"
        bag.mkdir()
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n")
        write_db3(bag / "run_0.db3", self.messages[:3])
        write_db3(bag / "run_1.db3", self.messages[3:])
        out = self.dir / "log.csv"
        p = run(bag, out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(rows_of(out.read_text())[1], self.expected)
        self.assertIn("5 messages on 2 topics", p.stderr)
        # An existing CSV is not replaced without --force, and is kept as it was.
        out.write_text("mine\n")
        p = run(bag, out)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn(f"lans-log2csv: {out} exists; pass --force to overwrite it", p.stderr)
        self.assertEqual(out.read_text(), "mine\n")
        p = run(bag, out, "--force")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(rows_of(out.read_text())[1], self.expected)
        p = run(bag, "--topics", "/imu*")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(rows_of(p.stdout)[1], [r for r in self.expected if r[0] == "/imu"])

    def test_bad_bags_exit_2_naming_the_file_and_write_nothing(self):
        junk = self.dir / "junk.db3"
        junk.write_bytes(b"not a database, just bytes" * 40)
        out = self.dir / "out.csv"
        no_db3 = self.dir / "no_db3"
        no_db3.mkdir()
        for bag, message in [(junk, "not a rosbag2 SQLite bag"), (self.dir / "missing.db3", "no such file"),
                             (no_db3, "without .db3 files"), (self.dir / "x.mcap", "no such file")]:
            p = run(bag, out)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(str(bag), p.stderr)
            self.assertIn(message, p.stderr)
            self.assertFalse(out.exists())
        empty = self.dir / "empty.db3"
        write_db3(empty, [])
        p = run(empty, out)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no messages", p.stderr)
        # A database without the rosbag2 tables.
        other = self.dir / "other.db3"
        sqlite3.connect(other).executescript("CREATE TABLE t(x); INSERT INTO t VALUES (1);")
        p = run(other)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no such table", p.stderr)


class Rosbag1(unittest.TestCase):
    def setUp(self):
        try:
            import genpy  # noqa: F401
            import rosbag  # noqa: F401
            from std_msgs.msg import Float64, String  # noqa: F401
        except ImportError as e:
            self.skipTest(f"ROS 1 bags: the rosbag/std_msgs modules are missing ({e}); "
                          "apt-get install python3-rosbag python3-std-msgs")
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def test_bag_written_by_rosbag(self):
        import genpy
        import rosbag
        from std_msgs.msg import Float64, String
        path = self.dir / "robot.bag"
        # Record times: two topics interleaved, one written out of order (rosbag indexes by time).
        written = [("/imu", T0 + 1_000_000, Float64(data=0.5)), ("/camera", T0 + 3_000_000, String(data="f0")),
                   ("/imu", T0 + 11_000_000, Float64(data=0.6)), ("/imu", T0 + 6_000_007, Float64(data=0.7)),
                   ("/camera", T0 + 40_000_000, String(data="f1"))]
        with rosbag.Bag(str(path), "w") as bag:
            for topic, t, msg in written:
                bag.write(topic, msg, t=genpy.Time(t // 10**9, t % 10**9))
        out = self.dir / "robot.csv"
        p = run(path, out)
        self.assertEqual(p.returncode, 0, p.stderr)
        header, rows = rows_of(out.read_text())
        self.assertEqual(header, ["channel", "timestamp_ns"])
        self.assertEqual(rows, sorted([(n, t) for n, t, _ in written], key=lambda r: r[1]))

    def test_not_a_bag(self):
        junk = self.dir / "junk.bag"
        junk.write_text("hello")
        p = run(junk)
        self.assertEqual(p.returncode, 2)
        self.assertIn(str(junk), p.stderr)
        self.assertIn("not a readable ROS 1 bag", p.stderr)


if __name__ == "__main__":
    unittest.main()
