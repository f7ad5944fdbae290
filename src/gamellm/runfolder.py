"""Run folders: one `run.json` that says what a run is, and the rules for starting and resuming.

Every command that writes results (`gamellm poacher`, `transport`, `tune`, a sweep's cells) owns
one folder through `RunFolder`:

- a fresh start refuses a folder that already holds a run (pass `--resume`, or another `--out`);
- `--resume` on a folder that holds no run starts one, so a command with `--resume` can simply
  be repeated;
- `--resume` on a run started with other arguments (the *fingerprint*: everything that changes
  the results, the resolved model spec included) is refused with one line naming each difference;
  the arguments a command lets grow (`grows`, e.g. the number of episodes) may be raised, which
  extends the run, never lowered;
- run.json names its `owner` (process id and host) while it runs: a run that stopped without
  saying so (SIGKILL, a power cut) reads as `interrupted` (`effective_status`), not `running`.

Files are written atomically (temporary file, then rename) and JSON-lines files are appended one
flushed line at a time, so an interrupted run leaves whole files and at most one torn last line,
which `read_jsonl` drops. run.json is a `RunRecord`; each kind of run narrows it to a model of its
own (its `kind` and `arguments`), which the command that owns the kind defines.
"""

from __future__ import annotations

import json
import math
import os
import socket
import time
from collections.abc import Callable, Hashable, Mapping, Sequence
from pathlib import Path
from typing import Any, Generic, Literal, TypeVar

from pydantic import ConfigDict, Field

from gamellm.errors import InputError
from gamellm.typed import Record, parse

RUN_FILE = "run.json"
#: every model call of a run, one JSON line each (written by the LLM layer)
TRANSCRIPT_FILE = "transcript.jsonl"
RUN_FORMAT: Literal["gamellm.run/1"] = "gamellm.run/1"
CREATED_FORMAT = "%Y-%m-%dT%H:%M:%SZ"  # UTC, for time.strftime
RUNNING, INTERRUPTED = "running", "interrupted"


def owner_now() -> dict[str, Any]:
    """The process that writes a run now: its id and host (run.json's `owner`)."""
    return {"pid": os.getpid(), "host": socket.gethostname()}


def _alive(pid: int) -> bool:
    """Whether process `pid` exists on this machine (unknown counts as alive)."""
    if os.name == "nt":  # os.kill(pid, 0) is no probe there
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def effective_status(stored: Mapping[str, Any]) -> str:
    """A run.json's status as a reader should report it: "running" only while its owner lives.

    A run killed with SIGKILL cannot say that it stopped; when its owner ran on this host and is
    gone, the run is "interrupted" (`--resume` continues it). An owner on another host, or none
    recorded, leaves the stored status as it is."""
    status = str(stored.get("status") or "")
    owner = stored.get("owner")
    if status != RUNNING or not isinstance(owner, Mapping):
        return status
    pid, host = owner.get("pid"), owner.get("host")
    if isinstance(pid, int) and host == socket.gethostname() and not _alive(pid):
        return INTERRUPTED
    return status


def refuse_if_running(stored: Mapping[str, Any], folder: Path) -> None:
    """Refuse to reopen a folder that another live process on this host is writing now (two
    writers would interleave their records); a dead owner, or one on another host, is no
    obstacle (`effective_status`)."""
    owner = stored.get("owner")
    if effective_status(stored) != RUNNING or not isinstance(owner, Mapping):
        return
    pid = owner.get("pid")
    if owner.get("host") == socket.gethostname() and isinstance(pid, int) and pid != os.getpid():
        raise InputError(
            f"--resume: {folder} is being run now by process {pid}; wait for it to end or stop "
            "it (Ctrl-C, kill) first"
        )


def _split_growing(
    arguments: Mapping[str, Any], grows: Sequence[str]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """`arguments` without the dotted paths `grows`, and those paths' values."""
    rest = json.loads(json.dumps(arguments))
    values: dict[str, Any] = {}
    for path in grows:
        *parents, leaf = path.split(".")
        node: Any = rest
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict) and leaf in node:
            values[path] = node.pop(leaf)
    return rest, values


A = TypeVar("A")


class Owner(Record):
    """The process that writes a run: its id and host."""

    pid: int
    """Its process id."""
    host: str
    """Its host name."""


class RunRecord(Record, Generic[A]):
    """run.json, the first file of every run folder (gamellm poacher, transport, tune): what
    the run is and how far it got. Each kind of run has a model of its own, narrowing `kind`
    and `arguments` (`RunRecord[ItsArguments]`) and naming the keys it adds."""

    model_config = ConfigDict(extra="allow")

    format: Literal["gamellm.run/1"]
    """The version of this layout; a resume refuses any other."""
    kind: str
    """Which command's run this is."""
    arguments: A
    """The run's fingerprint: everything that changes its results. A resume must repeat them."""
    created: str = Field(pattern=r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z$")
    """When the run started, in UTC (YYYY-MM-DDTHH:MM:SSZ)."""
    status: str
    """running while the run goes on, then how it ended (interrupted: by Ctrl-C or a signal; a
    reader reports a running run whose owner is gone as interrupted)."""
    message: str
    """How it ended, in words (empty while running)."""
    owner: Owner | None = None
    """The process that writes the run (absent in runs older than the owner)."""


R = TypeVar("R", bound=RunRecord[Any])


def json_safe(value: Any) -> Any:
    """Numpy scalars and arrays as plain values, non-finite floats as null, keys as strings."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def make_folder(path: Path, flag: str) -> None:
    """Create `path` (and its parents), or say in one line why it cannot be (InputError)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{flag} {path}: cannot create it ({exc.strerror or exc})") from None


def write_json(path: Path, payload: Any) -> None:
    """Write JSON atomically (temporary file, then rename)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(json_safe(payload), indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically, ending it with a newline."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")
    os.replace(tmp, path)


def append_jsonl(path: Path, record: Mapping[str, Any]) -> None:
    """Append one record as one line, flushed to disk (a kill loses nothing already written)."""
    line = json.dumps(json_safe(record), separators=(",", ":"))
    with path.open("a", encoding="utf-8") as fh:
        fh.write(line + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def read_jsonl(
    path: Path, key: Callable[[dict[str, Any]], Hashable] | None = None
) -> list[dict[str, Any]]:
    """Whole records of a JSON-lines file, the first of each `key`; the file is repaired if a
    torn line (a kill during a write) or a duplicate had to be dropped."""
    if not path.exists():
        return []
    kept_lines: list[str] = []
    records: list[dict[str, Any]] = []
    seen: set[Hashable] = set()
    repaired = False
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            record = json.loads(line)
            if not isinstance(record, dict):
                raise TypeError("not an object")
            ident = key(record) if key is not None else None
        except (json.JSONDecodeError, KeyError, TypeError, ValueError):
            repaired = True
            continue
        if key is not None:
            if ident in seen:
                repaired = True
                continue
            seen.add(ident)
        kept_lines.append(line)
        records.append(record)
    if repaired:
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(x + "\n" for x in kept_lines), encoding="utf-8")
        os.replace(tmp, path)
    return records


def describe_difference(old: Mapping[str, Any], new: Mapping[str, Any], at: str = "") -> str:
    """'key: was X, now Y; ...' for every key whose value differs, down to the innermost keys
    where both sides are mappings ('options.rollout_samples: was 16, now 3')."""
    parts = []
    for key in sorted(set(old) | set(new), key=str):
        was, now = old.get(key), new.get(key)
        if was == now:
            continue
        name = f"{at}.{key}" if at else str(key)
        if isinstance(was, Mapping) and isinstance(now, Mapping):
            parts.append(describe_difference(was, now, name))
        else:
            parts.append(f"{name}: was {was!r}, now {now!r}")
    return "; ".join(parts)


class RunFolder:
    """One run's folder and its `run.json`: {format, kind, arguments, status, message, ...}."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.run_file = self.root / RUN_FILE

    def path(self, name: str) -> Path:
        """A file of the run."""
        return self.root / name

    def holds_run(self, also: Sequence[str] = ()) -> bool:
        """True when the folder holds a run (its run.json, or any of the files `also`)."""
        return self.run_file.exists() or any((self.root / name).exists() for name in also)

    def open(
        self,
        kind: str,
        arguments: Mapping[str, Any],
        resume: bool,
        *,
        also: Sequence[str] = (),
        extra: Mapping[str, Any] | None = None,
        grows: Sequence[str] = (),
    ) -> dict[str, Any] | None:
        """Start a run (returns None) or reopen one for `--resume` (returns its run.json).

        `arguments` is the fingerprint; `also` names files whose presence means a run is here
        even without run.json; `extra` is written into a fresh run.json beside the arguments.
        `grows` names (dotted paths) the numbers of the fingerprint a resume may raise, to
        extend the run; run.json then records the new values. The owner is this process.
        """
        arguments = json.loads(json.dumps(json_safe(arguments)))  # tuples -> lists etc.
        if not self.holds_run(also):
            make_folder(self.root, "--out")
            record = RunRecord[dict[str, Any]](
                format=RUN_FORMAT,
                kind=kind,
                arguments=arguments,
                created=time.strftime(CREATED_FORMAT, time.gmtime()),
                status=RUNNING,
                message="",
                owner=Owner.model_validate(owner_now()),
                **(extra or {}),
            )
            write_json(self.run_file, record.model_dump(mode="json"))
            return None
        if not resume:
            raise InputError(
                f"--out {self.root}: already holds a run; pass --resume to continue it or "
                "choose another folder"
            )
        stored = self.read()
        refuse_if_running(stored, self.root)
        if stored.get("format") != RUN_FORMAT or stored.get("kind") != kind:
            raise InputError(
                f"--resume: {self.root} holds no {kind} run of this gamellm version "
                f"({RUN_FILE} says {stored.get('kind')!r}); choose another --out"
            )
        before = stored.get("arguments") or {}
        old_rest, old_grown = _split_growing(before, grows)
        new_rest, new_grown = _split_growing(arguments, grows)
        if old_rest != new_rest or set(old_grown) != set(new_grown):
            raise InputError(
                f"--resume: {self.root} was started with different arguments "
                f"({describe_difference(before, arguments)}); repeat the "
                "original arguments or choose another --out"
            )
        for path, was in old_grown.items():
            now = new_grown[path]
            if was != now and not (isinstance(was, int) and isinstance(now, int) and now > was):
                raise InputError(
                    f"--resume: {self.root} has {path} {was!r}; a resume can raise it to extend "
                    f"the run, not change it to {now!r} (repeat {was!r} or give more)"
                )
        stored = {**stored, "arguments": arguments, "owner": owner_now()}
        write_json(self.run_file, stored)
        return stored

    def read(self) -> dict[str, Any]:
        """The run.json record (InputError if it is missing or unreadable)."""
        try:
            data = json.loads(self.run_file.read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError(
                f"--resume: {self.root} holds results but no readable {RUN_FILE} ({exc.strerror});"
                " it was not written by gamellm (choose another --out)"
            ) from None
        except ValueError as exc:
            raise InputError(f"--resume: {self.run_file} is not valid JSON ({exc})") from None
        if not isinstance(data, dict):
            raise InputError(f"--resume: {self.run_file} is not a JSON object")
        return data

    def parse_run(self, model: type[R]) -> R:
        """run.json read as the kind's own `model` (InputError naming what does not fit)."""
        return parse(model, self.read(), str(self.run_file))

    def keep_lines(self, name: str, keep: Callable[[dict[str, Any]], bool]) -> None:
        """Rewrite the JSON-lines file `name` with only the records `keep` accepts (atomically;
        nothing is written when all are kept)."""
        path = self.root / name
        lines = read_jsonl(path)
        kept = [record for record in lines if keep(record)]
        if len(kept) != len(lines):
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text("".join(json.dumps(d) + "\n" for d in kept), encoding="utf-8")
            os.replace(tmp, path)

    def update(self, **changes: Any) -> None:
        """Merge `changes` into run.json (status, message, counts ...)."""
        write_json(self.run_file, {**self.read(), **changes})
