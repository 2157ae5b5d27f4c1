#!/usr/bin/env python3
"""An mbc run's log.lcm as numpy arrays, one table per channel.

    import mbc_log
    log = mbc_log.load("runs/forward-push/log.lcm")
    state = log["MBC_STATE"]          # {"log_time_s": (N,), "utime": (N,), "q": (N, 19), ...}
    t = state["utime"] * 1e-6

Events are decoded by the fingerprint their bytes start with, using the
Python message types that the build generates from lcmtypes/ (the package
`mbc` in build/python); the log is read with PyPI's `lcm` (lcm.EventLog).
Events that decode as no known type are counted in `undecoded`, by channel.

As a program it prints, for each channel, its type, its event count and its
fields' shapes, or with --json every field's values (for tests and scripts).
"""
import argparse
import json
import os
import struct
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_TYPES_DIR = os.path.join(HERE, "..", "..", "build", "python")


def message_types(types_dir=None):
    """{packed fingerprint: class} for every type of the generated package `mbc`."""
    path = os.path.abspath(types_dir or os.environ.get("MBC_PYTHON_TYPES") or DEFAULT_TYPES_DIR)
    if not os.path.isfile(os.path.join(path, "mbc", "__init__.py")):
        raise FileNotFoundError(
            "no generated Python message types in %s (build mbc first, or pass "
            "the build tree's python directory)" % path)
    if path not in sys.path:
        sys.path.insert(0, path)
    import mbc  # the generated package  # noqa: E402

    types = {}
    for name in dir(mbc):
        cls = getattr(mbc, name)
        if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
            types[cls._get_packed_fingerprint()] = cls
    return types


LOG_MAGIC = b"\xed\xa1\xda\x01"  # the sync word that starts every event of an LCM log


def _plain(value):
    """A decoded field as numbers, strings and nested lists (the generated
    decoders return some arrays as iterators)."""
    if isinstance(value, (str, bytes, bool, int, float)):
        return value
    return [_plain(v) for v in value]


def _column(values):
    """One field over all events: a numpy array (numbers), or a list (strings)."""
    values = [_plain(v) for v in values]
    if values and isinstance(values[0], (str, bytes)):
        return values
    return np.array(values)


def load(path, channels=None, types_dir=None):
    """Every decodable event of the log at `path`, as {channel: {field: array}}.

    Each table has `log_time_s` (the logger's receive time, seconds since the
    log's first event) and one entry per message field; a fixed array field
    becomes an (N, size) array. `channels` limits it to those channels. The
    result's key `undecoded` maps channels to their count of events that no
    known type decodes.
    """
    import lcm

    types = message_types(types_dir)
    with open(path, "rb") as f:
        head = f.read(4)
    if head and head != LOG_MAGIC:
        raise ValueError("not an LCM log (it does not start with an event's sync word)")
    wanted = set(channels) if channels else None
    rows, times, undecoded = {}, {}, {}
    t0 = None
    for event in lcm.EventLog(path, "r"):
        if t0 is None:
            t0 = event.timestamp
        if wanted is not None and event.channel not in wanted:
            continue
        cls = types.get(bytes(event.data[:8]))
        try:
            msg = cls.decode(event.data) if cls is not None else None
        except (ValueError, struct.error):  # a truncated or corrupted event
            msg = None
        if msg is None:
            undecoded[event.channel] = undecoded.get(event.channel, 0) + 1
            continue
        rows.setdefault(event.channel, []).append(msg)
        times.setdefault(event.channel, []).append((event.timestamp - t0) * 1e-6)
    tables = {}
    for channel, msgs in rows.items():
        table = {"log_time_s": np.array(times[channel])}
        for field in msgs[0].__slots__:
            table[field] = _column([getattr(m, field) for m in msgs])
        table["type"] = type(msgs[0]).__name__
        tables[channel] = table
    tables["undecoded"] = undecoded
    return tables


def _jsonable(table):
    out = {}
    for key, value in table.items():
        out[key] = value.tolist() if isinstance(value, np.ndarray) else value
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("log", help="an LCM log (e.g. runs/forward-push/log.lcm)")
    parser.add_argument("--channel", action="append", help="only this channel (repeatable)")
    parser.add_argument("--types", help="directory of the generated package `mbc` "
                        "(default: $MBC_PYTHON_TYPES, else build/python of this checkout)")
    parser.add_argument("--json", action="store_true", help="every field's values as JSON")
    args = parser.parse_args(argv)
    try:
        log = load(args.log, args.channel, args.types)
    except (IOError, OSError, ValueError) as e:
        print("mbc_log: %s: %s" % (args.log, e), file=sys.stderr)
        return 2
    undecoded = log.pop("undecoded")
    if args.json:
        json.dump({"channels": {c: _jsonable(t) for c, t in log.items()},
                   "undecoded": undecoded}, sys.stdout)
        print()
        return 0
    for channel, table in sorted(log.items()):
        n = len(table["log_time_s"])
        fields = ", ".join("%s%s" % (k, list(v.shape[1:]) if isinstance(v, np.ndarray) and v.ndim > 1 else "")
                           for k, v in table.items() if k not in ("type", "log_time_s"))
        print("%-24s %-24s %8d  %s" % (channel, table["type"], n, fields))
    for channel, n in sorted(undecoded.items()):
        print("%-24s %-24s %8d  (undecoded)" % (channel, "?", n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
