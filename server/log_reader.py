"""Reading a trial's MCAP log back, including one cut short by a crash (kill -9, power loss).

A finished file is read through its index (``mcap``'s seeking reader). A file without its summary
section (the writer died) is read record by record with ``mcap``'s stream reader up to the last
complete record; ``TrialLog.complete`` tells which happened.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from server.errors import RecorderError


@dataclass(frozen=True)
class LoggedMessage:
    topic: str
    schema_name: str
    log_time: int
    """Receive time (ns, the session clock anchored to the Unix epoch)."""
    publish_time: int
    """Source timestamp (ns since the Unix epoch)."""
    data: dict


@dataclass
class TrialLog:
    path: Path
    messages: list[LoggedMessage] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    schemas: dict[str, dict] = field(default_factory=dict)
    """JSON schema per schema name."""
    complete: bool = True
    """False when the file had no summary section (the writer was killed) and was read up to the cut."""

    def topics(self) -> set[str]:
        return {m.topic for m in self.messages}

    def on(self, topic: str) -> list[LoggedMessage]:
        return [m for m in self.messages if m.topic == topic]


def _message(schema: Schema | None, channel: Channel, message: Message) -> LoggedMessage:
    return LoggedMessage(channel.topic, schema.name if schema else "", message.log_time, message.publish_time,
                         json.loads(message.data))


def read_trial_log(path: str | Path) -> TrialLog:
    """All messages of the MCAP at ``path`` in log-time order (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise RecorderError(f"no trial log at {path}")
    log = TrialLog(path)
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is not None:
                for schema, channel, message in reader.iter_messages(log_time_order=True):
                    log.messages.append(_message(schema, channel, message))
                log.schemas = {s.name: json.loads(s.data) for s in summary.schemas.values()}
                for record in reader.iter_metadata():
                    log.metadata[record.name] = dict(record.metadata)
                return log
    except (McapError, EOFError, ValueError, OSError, KeyError):
        log.messages.clear()
    return _read_recovering(path)


def _read_recovering(path: Path) -> TrialLog:
    log = TrialLog(path, complete=False)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    with open(path, "rb") as f:
        records = StreamReader(f).records
        while True:
            try:
                record = next(records)
            except StopIteration:
                log.complete = True
                break
            except Exception:  # noqa: BLE001 - the tail of a killed writer's file: stop at the last whole record
                break
            if isinstance(record, Schema):
                schemas[record.id] = record
                log.schemas[record.name] = json.loads(record.data)
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Metadata):
                log.metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Message) and record.channel_id in channels:
                channel = channels[record.channel_id]
                try:
                    log.messages.append(_message(schemas.get(channel.schema_id), channel, record))
                except ValueError:
                    break
    log.messages.sort(key=lambda m: m.log_time)
    return log


def last_log_time_ns(path: str | Path) -> int | None:
    """The log time (Unix ns) of the last complete message of the MCAP at ``path``; None if it holds none."""
    messages = read_trial_log(path).messages
    return max((m.log_time for m in messages), default=None)
