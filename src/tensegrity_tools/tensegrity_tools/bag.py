"""MCAP bags with the rosbag2 (Jazzy) conventions, without rosbag2.

A bag is a folder with ``<name>_0.mcap`` and ``metadata.yaml``:

- MCAP profile ``ros2``; per type a schema ``pkg/msg/Name`` with encoding ``ros2msg``
  holding the full definition text, nested types appended after the rosbag2 separator
  line (``====...====`` then ``MSG: pkg/Name``); per topic a channel with message encoding
  ``cdr`` and metadata ``offered_qos_profiles`` (the same YAML text as in metadata.yaml)
  and ``topic_type_hash`` (RIHS01, from the interface's type description file);
- messages keep their CDR bytes (raw subscriptions), with log time (receive) and publish
  time; chunks of at most ``chunk_seconds`` (1 s) are compressed with zstd and flushed,
  so a killed recorder loses at most the last chunk;
- ``metadata.yaml`` follows rosbag2's version 9 layout so that ``ros2 bag info`` and
  ``ros2 bag play`` on a full ROS 2 Jazzy install read the bag. It is written at start
  and rewritten at each flush and at the end.

Readers (:func:`read_bag`) tolerate a truncated file: what can be read is returned and the
damage is reported. A recorder killed with SIGKILL leaves a file without its summary and
end magic, which other readers (``rosbags``, ``ros2 bag``) refuse: :func:`recover_bag`
rewrites every message that can be read into a properly closed, summarised MCAP with its
metadata.yaml (as ``mcap recover`` and ``ros2 bag reindex`` do), keeping the original file
as ``<name>.mcap.damaged``. What is lost is at most the chunk that was being written: at
most ``chunk_seconds`` (1 s) of messages.
"""

from __future__ import annotations

import os
import re
import struct
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import yaml

__all__ = [
    'message_definition',
    'type_hash',
    'qos_profile_yaml',
    'BagWriter',
    'read_bag',
    'BagInfo',
    'bag_info',
    'recover_bag',
    'decode_messages',
    'leads_with_stamp',
    'leading_stamp',
    'BagError',
    'run_name',
]

SEPARATOR = '=' * 80
ROSBAG2_VERSION = 9
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}


class BagError(RuntimeError):
    """A bag that cannot be read (missing, not MCAP, no schema...)."""


def _share_dirs() -> list[Path]:
    dirs = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / 'share')
    return dirs


def _interface_file(type_name: str, suffix: str) -> Path:
    pkg, kind, name = type_name.split('/')
    for share in _share_dirs():
        p = share / pkg / kind / f'{name}{suffix}'
        if p.is_file():
            return p
    raise BagError(f'no {suffix} file for {type_name} on AMENT_PREFIX_PATH')


_BUILTIN = {
    'bool',
    'byte',
    'char',
    'float32',
    'float64',
    'int8',
    'uint8',
    'int16',
    'uint16',
    'int32',
    'uint32',
    'int64',
    'uint64',
    'string',
    'wstring',
}


def _field_types(text: str, pkg: str) -> list[str]:
    types = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        parts = line.split()
        if len(parts) < 2 or '=' in line:  # blank, comment or a constant
            continue
        base = re.sub(r'\[.*\]$', '', parts[0])
        base = re.sub(r'<=\d+$', '', base)
        if base in _BUILTIN:
            continue
        if base == 'Header':
            base = 'std_msgs/Header'
        if '/' not in base:
            base = f'{pkg}/{base}'
        types.append(base)
    return types


def message_definition(type_name: str) -> str:
    """rosbag2's ``ros2msg`` schema text: the .msg file, then every nested type's."""
    main = _interface_file(type_name, '.msg').read_text()
    parts = [main.rstrip('\n')]
    seen = {type_name}
    queue = _field_types(main, type_name.split('/')[0])
    while queue:
        t = queue.pop(0)
        full = t if t.count('/') == 2 else t.replace('/', '/msg/', 1)
        if full in seen:
            continue
        seen.add(full)
        text = _interface_file(full, '.msg').read_text()
        short = full.replace('/msg/', '/')
        parts.append(f'{SEPARATOR}\nMSG: {short}\n{text.rstrip(chr(10))}')
        queue += _field_types(text, full.split('/')[0])
    return '\n'.join(parts) + '\n'


_STAMP_TYPES = {'Header', 'std_msgs/Header', 'std_msgs/msg/Header', 'builtin_interfaces/Time'}


def leads_with_stamp(type_name: str) -> bool:
    """True if the type's first field is a ``std_msgs/Header`` or a ``builtin_interfaces/
    Time`` (``rosgraph_msgs/Clock``): its serialized form then starts with the stamp.
    """
    for line in _interface_file(type_name, '.msg').read_text().splitlines():
        parts = line.split('#', 1)[0].split()
        if len(parts) >= 2 and '=' not in line:
            return parts[0] in _STAMP_TYPES
    return False


def leading_stamp(data: bytes) -> int | None:
    """The stamp [ns] at the start of a little-endian CDR message that leads with one
    (see :func:`leads_with_stamp`), or None (big-endian or too short).
    """
    if len(data) < 12 or data[1] != 0x01:  # encapsulation: CDR, little endian
        return None
    sec, nanosec = struct.unpack_from('<iI', data, 4)
    return sec * 1_000_000_000 + nanosec


def type_hash(type_name: str) -> str:
    """The RIHS01 type hash from the interface's generated type description (.json)."""
    import json

    data = json.loads(_interface_file(type_name, '.json').read_text())
    for entry in data.get('type_hashes', []):
        if entry.get('type_name') == type_name:
            return entry['hash_string']
    raise BagError(f'no type hash for {type_name}')


def qos_profile_yaml(
    reliability: str = 'reliable',
    durability: str = 'volatile',
    depth: int = 10,
    history: str = 'keep_last',
) -> str:
    """One offered QoS profile in rosbag2 version-9 YAML (a one-element list)."""
    profile = [
        {
            'history': history,
            'depth': depth,
            'reliability': reliability,
            'durability': durability,
            'deadline': dict(_INFINITE),
            'lifespan': dict(_INFINITE),
            'liveliness': 'automatic',
            'liveliness_lease_duration': dict(_INFINITE),
            'avoid_ros_namespace_conventions': False,
        }
    ]
    return yaml.safe_dump(profile, sort_keys=False)


@dataclass
class _Topic:
    name: str
    type: str
    channel_id: int
    qos: str
    hash: str
    count: int = 0


class BagWriter:
    """Write a rosbag2-compatible MCAP bag folder (see the module docstring)."""

    def __init__(
        self, folder: str | Path, chunk_seconds: float = 1.0, file_name: str | None = None
    ):
        from mcap.writer import CompressionType, Writer

        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=False)
        self.file_name = file_name or f'{self.folder.name}_0.mcap'
        self._stream = open(self.folder / self.file_name, 'wb')
        self._writer = Writer(
            self._stream, compression=CompressionType.ZSTD, chunk_size=4 * 1024 * 1024
        )
        self._writer.start(profile='ros2', library='tensegrity_tools.bag')
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, _Topic] = {}
        self.chunk_seconds = chunk_seconds
        self._last_flush = time.monotonic()
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.closed = False
        self._write_metadata()

    def add_topic(
        self,
        name: str,
        type_name: str,
        qos: str | None = None,
        definition: bytes | None = None,
        hash_string: str | None = None,
    ) -> None:
        """Add a topic (once) with its type and offered QoS (YAML).

        The schema text and type hash come from the installed interface files, or are
        given (``definition``, ``hash_string``: copied from another bag).
        """
        if name in self.topics:
            return
        if type_name not in self._schemas:
            data = definition if definition is not None else message_definition(type_name).encode()
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding='ros2msg', data=data
            )
        qos = qos or qos_profile_yaml()
        h = hash_string or type_hash(type_name)
        cid = self._writer.register_channel(
            topic=name,
            message_encoding='cdr',
            schema_id=self._schemas[type_name],
            metadata={'offered_qos_profiles': qos, 'topic_type_hash': h},
        )
        self.topics[name] = _Topic(name, type_name, cid, qos, h)

    def write(
        self,
        topic: str,
        data: bytes,
        log_time_ns: int,
        publish_time_ns: int | None = None,
        flush: bool = True,
    ) -> None:
        """Add one serialized message; with ``flush``, close the chunk once a second."""
        t = self.topics[topic]
        self._writer.add_message(
            channel_id=t.channel_id,
            log_time=log_time_ns,
            data=data,
            publish_time=publish_time_ns or log_time_ns,
            sequence=t.count,
        )
        t.count += 1
        self.start_ns = log_time_ns if self.start_ns is None else min(self.start_ns, log_time_ns)
        self.end_ns = log_time_ns if self.end_ns is None else max(self.end_ns, log_time_ns)
        if flush and self.due_for_flush():
            self.flush()

    def due_for_flush(self) -> bool:
        """True once ``chunk_seconds`` have passed since the last flush."""
        return time.monotonic() - self._last_flush >= self.chunk_seconds

    def flush(self) -> None:
        """Close the current chunk and push it to disk (what a SIGKILL would keep)."""
        self._writer.flush()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._last_flush = time.monotonic()
        self._write_metadata()

    def close(self) -> None:
        """Finish the MCAP file (summary, index) and write metadata.yaml."""
        if self.closed:
            return
        self._writer.finish()
        self._stream.close()
        self.closed = True
        self._write_metadata()

    def _write_metadata(self) -> None:
        start = self.start_ns or 0
        duration = (self.end_ns - self.start_ns) if self.start_ns is not None else 0
        total = sum(t.count for t in self.topics.values())
        info = {
            'rosbag2_bagfile_information': {
                'version': ROSBAG2_VERSION,
                'storage_identifier': 'mcap',
                'duration': {'nanoseconds': duration},
                'starting_time': {'nanoseconds_since_epoch': start},
                'message_count': total,
                'topics_with_message_count': [
                    {
                        'topic_metadata': {
                            'name': t.name,
                            'type': t.type,
                            'serialization_format': 'cdr',
                            'offered_qos_profiles': t.qos,
                            'type_description_hash': t.hash,
                        },
                        'message_count': t.count,
                    }
                    for t in self.topics.values()
                ],
                'compression_format': '',
                'compression_mode': '',
                'relative_file_paths': [self.file_name],
                'files': [
                    {
                        'path': self.file_name,
                        'starting_time': {'nanoseconds_since_epoch': start},
                        'duration': {'nanoseconds': duration},
                        'message_count': total,
                    }
                ],
                'custom_data': {},
                'ros_distro': 'jazzy',
            }
        }
        tmp = self.folder / 'metadata.yaml.tmp'
        tmp.write_text(yaml.safe_dump(info, sort_keys=False))
        tmp.replace(self.folder / 'metadata.yaml')


@dataclass
class BagMessage:
    topic: str
    type: str
    data: bytes
    log_time: int
    publish_time: int


@dataclass
class BagInfo:
    """What a bag holds: topics, counts, time span, and any damage found."""

    path: Path
    topics: dict[str, tuple[str, int]] = field(default_factory=dict)  # name -> (type, count)
    qos: dict[str, str] = field(default_factory=dict)  # name -> offered QoS profiles (YAML)
    start_ns: int | None = None  # None: no message (0 is a log time: a lockstep run's)
    end_ns: int = 0
    damaged: str = ''

    @property
    def duration(self) -> float:
        """From the first to the last message [s] (0 for a bag without messages)."""
        return 0.0 if self.start_ns is None else (self.end_ns - self.start_ns) * 1e-9


def _mcap_file(path: Path) -> Path:
    if path.is_dir():
        files = sorted(path.glob('*.mcap'))
        if not files:
            raise BagError(f'{path}: no .mcap file in the bag folder')
        return files[0]
    if not path.is_file():
        raise BagError(f'{path}: no such bag')
    return path


def read_bag(
    path: str | Path, topics: list[str] | None = None, report: BagInfo | None = None
) -> Iterator[BagMessage]:
    """Messages of a bag in file order. A truncated or corrupt file yields what can be read
    and notes the damage in ``report.damaged``.
    """
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    f = _mcap_file(Path(path))
    schemas, channels = {}, {}
    try:
        with open(f, 'rb') as stream:
            for record in StreamReader(stream, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ''))
                    if report is not None:
                        report.qos[record.topic] = record.metadata.get('offered_qos_profiles', '')
                elif isinstance(record, Message):
                    topic, type_name = channels.get(record.channel_id, ('', ''))
                    if topics and topic not in topics:
                        continue
                    yield BagMessage(
                        topic, type_name, record.data, record.log_time, record.publish_time
                    )
    except (McapError, EOFError, ValueError, OSError, struct.error) as exc:
        if report is not None:
            report.damaged = f'{type(exc).__name__}: {exc}'
        if not channels:
            raise BagError(f'{f}: not a readable MCAP file ({exc})') from exc


def bag_info(path: str | Path) -> BagInfo:
    """Topics, types, counts and duration (by reading the file, not the metadata)."""
    info = BagInfo(Path(path))
    for m in read_bag(path, report=info):
        typ, n = info.topics.get(m.topic, (m.type, 0))
        info.topics[m.topic] = (typ, n + 1)
        info.start_ns = m.log_time if info.start_ns is None else min(info.start_ns, m.log_time)
        info.end_ns = max(info.end_ns, m.log_time)
    return info


@dataclass
class RecoverReport:
    """What :func:`recover_bag` did: the bag written, messages kept, the damage found."""

    path: Path
    messages: int
    damage: str
    kept_original: Path | None


def _records(f: Path):
    """(schemas, channels, messages, damage) of an MCAP file, read as far as it goes."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    schemas, channels, messages, damage = {}, {}, [], ''
    try:
        with open(f, 'rb') as stream:
            for record in StreamReader(stream, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
    except (McapError, EOFError, ValueError, OSError, struct.error) as exc:
        damage = f'{type(exc).__name__}: {exc}'
    if not channels:
        raise BagError(f'{f}: no readable channel ({damage or "empty"}): nothing to recover')
    return schemas, channels, messages, damage


def recover_bag(path: str | Path, output: str | Path | None = None) -> RecoverReport:
    """Rewrite a damaged bag (a recorder killed mid-run) into a valid, summarised one.

    Every message that can be read is copied with its log and publish times, the schemas
    and channels (QoS, type hashes) as they were. With ``output`` None the bag is repaired
    in place and the damaged file kept beside it as ``<name>.mcap.damaged``; otherwise a
    new bag folder ``output`` is written and the original left untouched.

    Raises
    ------
    BagError
        If the file holds no readable channel, or ``output`` exists.
    """
    src_folder = Path(path) if Path(path).is_dir() else Path(path).parent
    f = _mcap_file(Path(path))
    schemas, channels, messages, damage = _records(f)
    in_place = output is None
    target = src_folder.parent / f'.{src_folder.name}.recovering' if in_place else Path(output)
    if target.exists():
        raise BagError(f'{target} exists')
    writer = BagWriter(target, chunk_seconds=float('inf'), file_name=f.name if in_place else None)
    for ch in channels.values():
        schema = schemas.get(ch.schema_id)
        if schema is None:
            continue
        writer.add_topic(
            ch.topic,
            schema.name,
            ch.metadata.get('offered_qos_profiles') or None,
            definition=schema.data,
            hash_string=ch.metadata.get('topic_type_hash') or None,
        )
    written = 0
    for m in sorted(messages, key=lambda m: m.log_time):
        ch = channels.get(m.channel_id)
        if ch is None or ch.topic not in writer.topics:
            continue
        writer.write(ch.topic, m.data, m.log_time, m.publish_time, flush=False)
        written += 1
    writer.close()
    if not in_place:
        return RecoverReport(target, written, damage, None)
    kept = f.with_name(f.name + '.damaged')
    f.replace(kept)
    (target / f.name).replace(f)
    (target / 'metadata.yaml').replace(src_folder / 'metadata.yaml')
    target.rmdir()
    return RecoverReport(src_folder, written, damage, kept)


def decode_messages(path: str | Path, topics: list[str]) -> dict[str, list[tuple[int, object]]]:
    """``topic -> [(log time [ns], decoded message), ...]`` for ``topics`` (mcap_ros2's
    decoder, from the schemas in the file: no ROS install needed). A truncated file gives
    what was read before the damage (reported on stderr).
    """
    import sys

    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list[tuple[int, object]]] = {t: [] for t in topics}
    f = _mcap_file(Path(path))
    count = 0
    try:
        with open(f, 'rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for _, channel, message, msg in reader.iter_decoded_messages(topics=topics):
                out[channel.topic].append((message.log_time, msg))
                count += 1
    except (McapError, EOFError, ValueError, OSError, struct.error) as exc:
        if not count:
            raise BagError(f'{f}: not a readable MCAP file ({exc})') from exc
        print(f'{path}: stopped reading: {exc}', file=sys.stderr)
    return out


#: Bag folder names that say nothing of the run: its folder names it instead.
GENERIC_BAG_NAMES = ('bag', 'bags', 'recording', 'rosbag')


def run_name(bag: Path) -> str:
    """The run's name for the figures' titles: the bag's folder, or, for a folder called
    only ``bag`` (``scripts/demo.sh`` writes ``<run>/bag``), the run folder it is in.

    Examples
    --------
    >>> run_name(Path('runs/demo_square10/bag')), run_name(Path('runs/friction_step'))
    ('demo_square10', 'friction_step')
    """
    path = Path(bag).resolve()
    name = path.stem if path.suffix == '.mcap' else path.name
    if name.lower() in GENERIC_BAG_NAMES and path.parent.name:
        return path.parent.name
    return name
