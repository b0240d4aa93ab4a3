"""A real OpenSSH `sshd`, started by a test on 127.0.0.1 with the README's `Match User` block.

The block is read from README.md ("Over SSH"), so the documented configuration is the tested
one; only the account (the user running the test: root logs in with
`PermitRootLogin prohibit-password`), the door's command (this checkout's Python) and the
study folder are swapped in. A temporary host key and client key, `UsePAM no`, `StrictModes
no` (the keys live in a temporary folder), and `-D -e`: sshd stays the test's own child and
logs to its stderr.
"""

from __future__ import annotations

import os
import pwd
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pexpect

from tests.doors.terminal import Screen, has_words, wait_until

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
SSHD = shutil.which("sshd", path="/usr/sbin:/usr/local/sbin:/sbin:" + os.environ.get("PATH", ""))
SSH = shutil.which("ssh")
SSH_KEYGEN = shutil.which("ssh-keygen")
PRIVSEP_DIR = Path("/run/sshd")
README_ACCOUNT = "wumpus-study"
README_COMMAND = "/usr/local/bin/wumpus-tui"
README_FOLDER = "/srv/wumpus-study"


def missing() -> str | None:
    """Why a real sshd cannot run here (None: it can)."""
    if SSHD is None or SSH is None or SSH_KEYGEN is None:
        return "OpenSSH (openssh-server and openssh-client) is not installed"
    if os.geteuid() != 0:
        return "sshd must run as root to log a user in (the CI runs as root)"
    return None


def readme_block() -> str:
    """The `sshd_config` block of the README's "Over SSH" section, as written there."""
    text = README.read_text(encoding="utf-8")
    found = re.search(r"```sshd_config\n(.*?)```", text, re.DOTALL)
    assert found, "README.md has no ```sshd_config block"
    return found.group(1)


def door_command() -> str:
    """`wumpus-tui` as sshd should run it here: this checkout's code, one torch thread."""
    return " ".join(
        [
            "env",
            shlex.quote(f"PYTHONPATH={REPO}"),
            "OMP_NUM_THREADS=1",
            "MKL_NUM_THREADS=1",
            shlex.quote(sys.executable),
            "-P",
            "-m",
            "wumpus_tui",
        ]
    )


def test_block(folder: Path, user: str) -> str:
    """The README's block for `user`, this checkout's command and `folder`."""
    block = readme_block()
    assert f"Match User {README_ACCOUNT}\n" in block
    assert f"ForceCommand {README_COMMAND} study join {README_FOLDER}\n" in block
    block = block.replace(f"Match User {README_ACCOUNT}\n", f"Match User {user}\n")
    return block.replace(
        f"ForceCommand {README_COMMAND} study join {README_FOLDER}\n",
        f"ForceCommand {door_command()} study join {shlex.quote(str(folder))}\n",
    )


def free_port() -> int:
    """A TCP port nobody listens on now, on 127.0.0.1."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class Sshd:
    """sshd on 127.0.0.1:`port` serving `folder`'s study through the README's block."""

    def __init__(self, folder: Path, work: Path) -> None:
        self.folder = folder
        self.work = work
        self.user = pwd.getpwuid(os.geteuid()).pw_name
        self.port = free_port()
        self.key = work / "client_key"
        self.process: subprocess.Popen[bytes] | None = None
        self.log = work / "sshd.log"

    def config(self) -> str:
        """The whole sshd_config: the test's server lines, then the README's block."""
        host_key = self.work / "host_key"
        return "\n".join(
            [
                "ListenAddress 127.0.0.1",
                f"Port {self.port}",
                f"HostKey {host_key}",
                "PidFile none",
                "UsePAM no",
                "StrictModes no",
                "PermitRootLogin prohibit-password",
                "PubkeyAuthentication yes",
                "PasswordAuthentication no",
                "KbdInteractiveAuthentication no",
                f"AuthorizedKeysFile {self.work / 'authorized_keys'}",
                f"AllowUsers {self.user}",
                "LogLevel VERBOSE",
                test_block(self.folder, self.user),
            ]
        )

    def start(self) -> None:
        """Keys, config, then sshd; returns once it listens."""
        for name in ("host_key", "client_key"):
            subprocess.run(
                [SSH_KEYGEN, "-q", "-t", "ed25519", "-N", "", "-f", str(self.work / name)],
                check=True,
            )
        shutil.copy(self.work / "client_key.pub", self.work / "authorized_keys")
        config = self.work / "sshd_config"
        config.write_text(self.config(), encoding="utf-8")
        PRIVSEP_DIR.mkdir(mode=0o755, exist_ok=True)  # Debian's sshd needs it (as root)
        subprocess.run([SSHD, "-t", "-f", str(config)], check=True)
        self.process = subprocess.Popen(
            [SSHD, "-D", "-e", "-f", str(config)],
            stdout=subprocess.DEVNULL,
            stderr=self.log.open("wb"),
        )
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            with socket.socket() as probe:
                if probe.connect_ex(("127.0.0.1", self.port)) == 0:
                    return
            time.sleep(0.05)
        raise AssertionError(f"sshd did not listen:\n{self.log.read_text()}")

    def stop(self) -> None:
        """End sshd (its sessions end with it)."""
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()

    def ssh_argv(self, *command: str, options: tuple[str, ...] = ()) -> list[str]:
        """`ssh -tt` to the study account, no config of the machine's, no known-hosts file;
        `options` are more `-o` settings."""
        return [
            SSH,
            "-tt",
            *(part for option in options for part in ("-o", option)),
            "-F",
            "/dev/null",
            "-i",
            str(self.key),
            "-p",
            str(self.port),
            "-o",
            "StrictHostKeyChecking=no",
            "-o",
            "UserKnownHostsFile=/dev/null",
            "-o",
            "BatchMode=yes",
            "-o",
            "IdentitiesOnly=yes",
            "-o",
            "LogLevel=ERROR",
            "-o",
            "SendEnv=LANG LC_*",  # as Debian's ssh_config sends them
            f"{self.user}@127.0.0.1",
            *command,
        ]

    def login(
        self,
        *command: str,
        columns: int = 80,
        lines: int = 24,
        env: dict[str, str] | None = None,
        options: tuple[str, ...] = (),
    ) -> Login:
        """An `ssh -tt` login through a pty of `columns` x `lines`; the client's environment
        is PATH, TERM (xterm-256color unless `env` says) and `env` (default: LANG=C.UTF-8)."""
        base = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "TERM": "xterm-256color"}
        base.update({"LANG": "C.UTF-8"} if env is None else env)
        argv = self.ssh_argv(*command, options=options)
        child = pexpect.spawn(argv[0], argv[1:], dimensions=(lines, columns), env=base)
        return Login(child, Screen(columns, lines))


class Login:
    """One participant's ssh session: keys in, the screen they see."""

    def __init__(self, child: pexpect.spawn, screen: Screen) -> None:
        self.child = child
        self.screen = screen

    def pump(self) -> None:
        """Feed what arrived to the screen."""
        while True:
            try:
                data = self.child.read_nonblocking(65536, timeout=0)
            except (pexpect.TIMEOUT, pexpect.EOF):
                return
            if not data:
                return
            self.screen.feed(data)

    def wait_for(self, *words: str, timeout: float = 20.0) -> None:
        """Until every one of `words` is on the screen."""
        wait_until(self.pump, lambda: has_words(self.screen, *words), timeout, self.describe)

    def describe(self) -> str:
        """The screen, for a failure's message."""
        return self.screen.text

    def send(self, keys: str) -> None:
        """Type `keys` (escape sequences included)."""
        self.child.send(keys)

    def drop(self) -> None:
        """The connection drops: the ssh client is killed (sshd hangs up on the door)."""
        self.child.kill(signal.SIGKILL)
        self.child.close(force=True)

    def wait_closed(self, timeout: float = 20.0) -> int | None:
        """Until ssh exits (the door left); its exit status."""
        deadline = time.monotonic() + timeout
        while self.child.isalive() and time.monotonic() < deadline:
            self.pump()
            time.sleep(0.02)
        self.pump()
        self.child.close(force=True)
        return self.child.exitstatus
