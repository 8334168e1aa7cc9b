"""Ray for ``arm6r sweep``: an embedded instance with every process bound to 127.0.0.1 (or an
existing cluster), and a watchdog that stops the embedded instance's processes when the
driver dies, even by SIGKILL."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading

__all__ = ["LOOPBACK", "init_ray", "is_loopback", "start_watchdog", "stop_watchdog", "watch_driver"]

#: The address every process of the embedded Ray instance binds to and talks to.
LOOPBACK = "127.0.0.1"


def is_loopback(address: str) -> bool:
    host = address.split("://")[-1].rsplit(":", 1)[0].strip("[]")
    return host in ("127.0.0.1", "localhost", "::1")


def init_ray(address: str | None, num_cpus: int):
    """Start the embedded instance on 127.0.0.1 (or join ``address``); returns the ray
    module and the watchdog process (None when joining a cluster)."""
    # Ray reads RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER when it is imported: set before the import,
    # "0" makes its node address the given 127.0.0.1 (with "1", Linux's default, Ray swaps
    # 127.0.0.1 for the machine's interface address and every process listens there)
    if not address or is_loopback(address):
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")          # nothing talks to the outside
    os.environ["TUNE_DISABLE_SIGINT_HANDLER"] = "1"                  # ours stops the sweep (_Signals)
    import ray
    import ray.util

    if address:
        os.environ.setdefault("RAY_AUTH_MODE", "token")
        ray.init(address=address, log_to_driver=False)
        return ray, None
    if ray.util.get_node_ip_address() != LOOPBACK:
        raise RuntimeError(f"Ray was imported before the sweep could keep it on {LOOPBACK}: an embedded instance "
                           f"would listen on {ray.util.get_node_ip_address()}; set "
                           "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 in the environment")
    from arm6r_gym.agents.evaluate import children_ignore_sigint

    watchdog = start_watchdog()
    try:
        # Ray's processes (GCS, raylet, the trials' workers) never see SIGINT: a Ctrl-C, which the
        # terminal sends to the whole job, reaches the driver alone, which lets the trials save first
        with children_ignore_sigint():
            ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, _node_ip_address=LOOPBACK,
                     log_to_driver=False, configure_logging=False)
    except BaseException:
        stop_watchdog(watchdog)
        raise
    return ray, watchdog


_CLEAN_STOP = b"stop\n"                            # what the driver writes before it closes the pipe


def start_watchdog() -> subprocess.Popen | None:
    """A small process outside the driver's session that stops the Ray processes the driver
    started when the driver dies, even by SIGKILL (see :func:`watch_driver`)."""
    code = "import sys; from arm6r_gym.agents.ray_local import watch_driver; watch_driver(int(sys.argv[1]))"
    try:
        proc = subprocess.Popen([sys.executable, "-c", code, str(os.getpid())], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, start_new_session=True)
    except OSError as err:
        print(f"arm6r sweep: warning: no watchdog ({err}): a killed driver leaves Ray's agents for a minute",
              file=sys.stderr)
        return None
    proc.stdout.readline()                         # "ready": its first look at the driver's children
    return proc


def stop_watchdog(proc: subprocess.Popen | None) -> None:
    """Close the watchdog's pipe: it stops whatever Ray left (nothing, normally) and exits."""
    if proc is None:
        return
    with contextlib.suppress(OSError):
        proc.stdin.write(_CLEAN_STOP)
        proc.stdin.flush()
    with contextlib.suppress(OSError):
        proc.stdin.close()
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)
    proc.stdout.close()


def watch_driver(driver_pid: int, period_s: float = 0.25) -> None:
    """The sweep's watchdog: while its stdin is open, note every descendant of the driver
    (the Ray processes: GCS, raylet, agents, workers, and their children); at end of file
    (the driver wrote its stop word and closed it after ``ray.shutdown()``, or it died:
    end of file without the word) stop those still running,
    each by its PID (SIGTERM, then SIGKILL after 3 s). A killed driver's GCS and raylet die
    with it (Ray's own parent-death signal), its workers within seconds, but Ray's
    dashboard and runtime-env agents would otherwise keep running, and listening, for
    about a minute."""
    import psutil

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        driver = psutil.Process(driver_pid)
    except psutil.Error:
        return
    seen: dict[int, psutil.Process] = {}

    def look() -> None:
        with contextlib.suppress(psutil.Error):
            for child in driver.children(recursive=True):
                if child.pid != os.getpid():
                    seen.setdefault(child.pid, child)

    closed, said = threading.Event(), bytearray()

    def wait_for_eof() -> None:
        with contextlib.suppress(OSError):
            while chunk := sys.stdin.buffer.read1(4096):
                said.extend(chunk)
        closed.set()

    threading.Thread(target=wait_for_eof, daemon=True).start()
    look()
    print("ready", flush=True)
    while not closed.wait(period_s):
        look()
    look()
    died = _CLEAN_STOP not in said                 # end of file without the driver's word: it died
    left = [p for p in seen.values() if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
    for p in left:
        with contextlib.suppress(psutil.Error):
            p.terminate()
    _, alive = psutil.wait_procs(left, timeout=3)
    for p in alive:
        with contextlib.suppress(psutil.Error):
            p.kill()
    if died:                                      # said even when Ray's own signals left nothing to stop
        with contextlib.suppress(OSError):
            print(f"arm6r sweep: watchdog: the driver {driver_pid} died; {len(left)} of its {len(seen)} Ray "
                  "processes were still running and were stopped", file=sys.stderr, flush=True)


