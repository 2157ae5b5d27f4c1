#!/usr/bin/env python3
"""Writes the binary seeds of tests/fuzz/corpus (state, command, tick, estimator).

The LCM messages are encoded by the Python code that lcm-gen writes for
lcmtypes/ (into a temporary folder); the tick records are raw doubles in
little-endian order, as fuzz_tick.cpp reads them on x86-64. The text seeds
(scenario, push_script, urdf) and the inputs that once broke a target are
kept by hand.
"""
import math
import os
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
STANDING_Q = [0, 0, 0.85, 1, 0, 0, 0,
              0, 0, -0.3, 0.6, -0.3, 0, 0, 0, -0.3, 0.6, -0.3, 0]


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def seal(data):
    """The closing crc32 field: CRC-32 of the bytes before it, big-endian (bus/seal.h)."""
    return data[:-4] + struct.pack(">I", zlib.crc32(data[:-4]))


def state(mbc, run_id=7, seq=11, utime=11000, q=None, v=None, contact=(True, True)):
    s = mbc.lcmt_robot_state()
    s.utime, s.run_id, s.seq = utime, run_id, seq
    s.q = list(q if q is not None else STANDING_Q)
    s.v = list(v if v is not None else [0.0] * 18)
    s.foot_contact = list(contact)
    return seal(s.encode())


def command(mbc, run_id=7, seq=11, tau=None, mode=0):
    c = mbc.lcmt_joint_command()
    c.utime, c.run_id, c.seq = 1000 * seq, run_id, seq
    c.tau = list(tau if tau is not None else [1.5 * i - 8 for i in range(12)])
    c.mode = mode
    return seal(c.encode())


def push(mbc, body="torso"):
    p = mbc.lcmt_push_request()
    p.utime, p.run_id, p.push_id = 0, 7, 3
    p.body = body
    p.point = [0.0, 0.0, 0.1]
    p.force = [120.0, 0.0, 0.0]
    p.start_time, p.duration = -1.0, 0.1
    return p.encode()


def tick_record(q, v=None, friction=(0.8, 0.8), contact=(1, 1)):
    v = v if v is not None else [0.0] * 18
    return struct.pack("<19d18d2d2B", *q, *v, *friction, *contact)


def estimator_record(dt, gyro, accel, joints, wrenches):
    return struct.pack("<31d", dt, *gyro, *accel, *joints, *wrenches)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        lcm_files = [os.path.join(ROOT, "lcmtypes", f)
                     for f in sorted(os.listdir(os.path.join(ROOT, "lcmtypes"))) if f.endswith(".lcm")]
        subprocess.run(["lcm-gen", "-p", "--ppath", tmp] + lcm_files, check=True,
                       stdout=subprocess.DEVNULL)
        sys.path.insert(0, tmp)
        import mbc  # noqa: E402 (generated just above)
        from mbc import lcmt_robot_state, lcmt_joint_command, lcmt_push_request, lcmt_text_status  # noqa: F401

        ok = state(mbc)
        write("state", "standing", ok)
        write("state", "first_of_run", state(mbc, run_id=9, seq=0, utime=0))
        write("state", "left_support", state(mbc, contact=(True, False)))
        write("state", "moving", state(mbc, v=[0.3, -0.1, 0.05, 0.2, 0.1, -0.3] + [0.5] * 12))
        nan_q = list(STANDING_Q)
        nan_q[9] = math.nan
        write("state", "nan_joint", state(mbc, q=nan_q))
        zero_quat = list(STANDING_Q)
        zero_quat[3] = 0.0
        write("state", "zero_quaternion", state(mbc, q=zero_quat))
        write("state", "inf_rate", state(mbc, v=[math.inf] + [0.0] * 17))
        write("state", "old_seq", state(mbc, seq=3, utime=3000))
        write("state", "truncated", ok[:-5])
        write("state", "trailing_byte", ok + b"\0")
        write("state", "command_bytes", command(mbc))
        write("state", "corrupted", ok[:40] + bytes([ok[40] ^ 0x20]) + ok[41:])

        cmd = command(mbc)
        write("command", "valid", cmd)
        write("command", "other_run", command(mbc, run_id=8))
        write("command", "nan_torque", command(mbc, tau=[0.0] * 11 + [math.nan]))
        write("command", "inf_torque", command(mbc, tau=[-math.inf] + [0.0] * 11))
        write("command", "truncated", cmd[:40])
        write("command", "trailing_bytes", cmd + b"\1\2\3")
        write("command", "state_bytes", ok)
        write("command", "corrupted", cmd[:30] + bytes([cmd[30] ^ 0x01]) + cmd[31:])
        write("command", "unsealed", cmd[:-4] + b"\0\0\0\0")
        write("command", "damping", command(mbc, seq=12, mode=1))
        write("command", "unknown_mode", command(mbc, mode=5))
        write("command", "over_limit", command(mbc, tau=[0.0] * 5 + [400.0] + [0.0] * 6))
        write("command", "future_seq", command(mbc, seq=25))
        write("command", "push", push(mbc))
        write("command", "push_long_body", push(mbc, body="b" * 200))
        write("command", "push_empty_body", push(mbc, body=""))
        t = mbc.lcmt_text_status()
        t.utime, t.run_id, t.source, t.level, t.code = 5, 7, "mbc-sim", 0, 1
        t.text = "scenario forward-push, run_id 7, lockstep"
        write("command", "text_status", t.encode())

        standing = tick_record(STANDING_Q)
        write("tick", "standing_ceres", b"\0" + standing)
        write("tick", "standing_active_set", b"\1" + standing)
        write("tick", "standing_angular_priority", b"\4" + standing * 2)
        write("tick", "left_support", b"\0" + tick_record(STANDING_Q, contact=(1, 0)))
        write("tick", "right_support_slippery", b"\1" + tick_record(STANDING_Q, friction=(0.0, 0.1), contact=(0, 1)))
        write("tick", "no_contact", b"\0" + tick_record(STANDING_Q, contact=(0, 0)))
        pushed_v = [0.4, 0.1, 0.0, 0.0, 0.5, 0.2] + [0.3, -0.2] * 6
        write("tick", "pushed_four_ticks", b"\2" + tick_record(STANDING_Q, pushed_v) * 4)
        tilted = list(STANDING_Q)
        tilted[3:7] = [math.cos(0.3), math.sin(0.3), 0.0, 0.0]
        write("tick", "tilted_base", b"\0" + tick_record(tilted))
        huge = list(STANDING_Q)
        huge[0] = 1e300
        write("tick", "huge_position", b"\1" + tick_record(huge))
        write("tick", "nan_then_standing", b"\0" + tick_record([math.nan] * 19) + standing)

        loaded = [0.0] * 5 + [250.0]
        still = estimator_record(1e-3, [0.0] * 3, [0.0, 0.0, 9.81], STANDING_Q[7:], loaded + loaded)
        write("estimator", "standing_start", b"\0" + still * 4)
        write("estimator", "reset_standing", b"\1" + still * 4)
        write("estimator", "left_only", b"\1" + estimator_record(
            1e-3, [0.1, -0.2, 0.05], [0.3, 0.2, 9.7], STANDING_Q[7:], loaded + [0.0] * 6) * 3)
        write("estimator", "nan_then_standing", b"\1" + estimator_record(
            math.nan, [math.nan] * 3, [math.nan] * 3, [math.nan] * 12, [math.nan] * 12) + still * 2)
        write("estimator", "spinning_no_contact", b"\1" + estimator_record(
            0.02, [30.0, -10.0, 5.0], [150.0, 0.0, 0.0], STANDING_Q[7:], [0.0] * 12) * 16)
        write("estimator", "huge_joints", b"\1" + estimator_record(
            1e-3, [0.0] * 3, [0.0, 0.0, 9.81], [1e300] * 12, loaded + loaded) * 2)


if __name__ == "__main__":
    main()
