#!/usr/bin/python3
"""The ROS node test: its own roscore on a free port, objrecon_node through the repository's
launch file, then the checker (ros_node_check), which plays real frames and checks the messages.
Everything started here is stopped again, also on failure or timeout. Missing shared data fails
under CI=true and skips elsewhere (prints "objrecon-skip:", ctest's skip expression)."""

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from pathlib import Path


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(cmd, env, log):
    # A new session per child, so that stopping it also stops what it started (roscore's rosout
    # and master, roslaunch's node).
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop(proc, grace=10.0):
    if proc is None or proc.poll() is not None:
        return
    for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            pass


def master_up(uri, proc, timeout):
    """Polls the master's getPid until it answers; False when roscore exits or time runs out."""
    master = xmlrpc.client.ServerProxy(uri)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            return False
        try:
            code, _, _ = master.getPid("/objrecon_ros_test")
            if code == 1:
                return True
        except (OSError, xmlrpc.client.Error):
            pass
        time.sleep(0.1)
    return False


def bad_parameter_is_fatal(node, env):
    """A second node with ~segmenter:=none must exit 1 with one fatal line naming the parameter."""
    try:
        p = subprocess.run([node, "__name:=objrecon_bad", "_segmenter:=none"], env=env, timeout=60,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    except subprocess.TimeoutExpired:
        print("error: objrecon_node with a bad parameter did not exit within 60 s")
        return False
    want = "objrecon_node: ~segmenter: 'none' is not one of geometric, yolact"
    if p.returncode != 1 or "FATAL" not in p.stdout or want not in p.stdout:
        print(f"error: objrecon_node with a bad parameter: exit {p.returncode}, expected 1 and a FATAL "
              f"line containing \"{want}\"; output:\n{p.stdout}")
        return False
    return True


def tail(path, lines=60):
    text = Path(path).read_text(errors="replace").splitlines()
    return "\n".join(text[-lines:])


def main():
    # ctest stops a test past its TIMEOUT with SIGTERM: unwind, so that `finally` stops roscore.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    ap = argparse.ArgumentParser()
    ap.add_argument("--checker", required=True)
    ap.add_argument("--launch", required=True)
    ap.add_argument("--node", required=True, help="objrecon_node, also started alone with a bad parameter")
    ap.add_argument("--package-path", required=True, help="folder holding the objrecon ROS package")
    ap.add_argument("--data", required=True, help="../shared/data")
    ap.add_argument("--launch-arg", action="append", default=[], help="NAME:=VALUE for roslaunch")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds for the checker")
    args = ap.parse_args()

    data = Path(os.environ.get("OBJRECON_DATA_DIR", args.data))
    if not (data / "ycbv" / "0001").is_dir():
        msg = f"shared data missing: {data / 'ycbv' / '0001'}"
        if os.environ.get("CI") == "true":
            print("error: " + msg)
            return 1
        print("objrecon-skip: " + msg)
        return 0

    with tempfile.TemporaryDirectory(prefix="objrecon_ros_test_") as tmp:
        env = dict(os.environ)
        env["ROS_HOME"] = tmp
        env["ROS_LOG_DIR"] = os.path.join(tmp, "log")
        env["ROS_IP"] = "127.0.0.1"
        env.pop("ROS_HOSTNAME", None)
        env["ROS_PACKAGE_PATH"] = os.pathsep.join(
            p for p in (args.package_path, os.environ.get("ROS_PACKAGE_PATH", "")) if p)
        env["OBJRECON_DATA_DIR"] = str(data)
        core = launch = None
        core_log = os.path.join(tmp, "roscore.out")
        launch_log = os.path.join(tmp, "roslaunch.out")
        rc = 1
        try:
            for _ in range(3):  # the free port may be taken between the check and roscore's bind
                port = free_port()
                uri = f"http://127.0.0.1:{port}"
                env["ROS_MASTER_URI"] = uri
                with open(core_log, "w") as log:
                    core = start(["roscore", "-p", str(port)], env, log)
                if master_up(uri, core, 30.0):
                    break
                stop(core)
                core = None
            if core is None:
                print("error: roscore did not start\n" + tail(core_log))
                return 1
            with open(launch_log, "w") as log:
                # The checker's oracle uses the same depth units (YCB-Video's) and thread count.
                launch = start(["roslaunch", args.launch, "depth_units_per_metre:=10000", "threads:=2",
                                "output:=screen"] + args.launch_arg, env, log)
            try:
                checker = subprocess.run([args.checker], env=env, timeout=args.timeout)
                rc = checker.returncode
            except subprocess.TimeoutExpired:
                print(f"error: the checker ran past {args.timeout} s")
                rc = 1
            if launch.poll() is not None:
                print(f"error: roslaunch (objrecon_node) exited early with {launch.returncode}")
                rc = 1
            if rc == 0 and not bad_parameter_is_fatal(args.node, env):
                rc = 1
        finally:
            stop(launch)
            stop(core)
            if rc != 0:
                for name, path in (("roscore", core_log), ("roslaunch", launch_log)):
                    if os.path.exists(path):
                        print(f"--- {name} output (last lines) ---\n{tail(path)}")
        return rc


if __name__ == "__main__":
    sys.exit(main())
