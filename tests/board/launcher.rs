//! Starts and stops the QEMU board of `scripts/board-sim`.

use std::{
    io::{BufRead, BufReader, Read},
    os::unix::process::CommandExt,
    path::Path,
    process::{Child, Command, Stdio},
    sync::{Arc, Mutex, mpsc},
    thread,
    time::{Duration, Instant},
};

/// How long the launcher may take to print the board's address: it builds the image first
/// when it is stale (a fresh clone's first run compiles the firmware workspace).
const START: Duration = Duration::from_secs(900);

/// A QEMU board on a free loopback port, stopped (with its launcher) when dropped.
pub struct BoardSim {
    child: Child,
    /// The address to give `--port`: `tcp:127.0.0.1:PORT`.
    pub port: String,
    console: Arc<Mutex<String>>,
}

fn qemu_installed() -> bool {
    Command::new("qemu-system-arm")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

impl BoardSim {
    /// Starts `scripts/board-sim --port 0`; `None` (said on stderr) without QEMU.
    pub fn start() -> Option<Self> {
        if !qemu_installed() {
            eprintln!(
                "skipped: qemu-system-arm is not installed (scripts/board-sim needs it; \
                 scripts/test installs it)"
            );
            return None;
        }
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/board-sim");
        let mut child = Command::new(script)
            .args(["--port", "0"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            // Its own process group: the launcher, QEMU and the console's pipe stop together.
            .process_group(0)
            .spawn()
            .expect("scripts/board-sim starts");
        let console = Arc::new(Mutex::new(String::new()));
        let (tx, rx) = mpsc::channel();
        let stdout = child.stdout.take().expect("piped stdout");
        let seen = Arc::clone(&console);
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if let Some(port) = line.strip_prefix("board-sim: ") {
                    let _ = tx.send(port.to_string());
                }
                if let Ok(mut c) = seen.lock() {
                    c.push_str(&line);
                    c.push('\n');
                }
            }
        });
        let mut stderr = child.stderr.take().expect("piped stderr");
        let seen = Arc::clone(&console);
        thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n @ 1..) = stderr.read(&mut buf) {
                if let Ok(mut c) = seen.lock() {
                    c.push_str(&String::from_utf8_lossy(&buf[..n]));
                }
            }
        });
        let deadline = Instant::now() + START;
        let port = loop {
            if let Ok(port) = rx.recv_timeout(Duration::from_millis(200)) {
                break port;
            }
            if let Ok(Some(status)) = child.try_wait() {
                panic!(
                    "scripts/board-sim exited with {status}:\n{}",
                    console.lock().map(|c| c.clone()).unwrap_or_default()
                );
            }
            assert!(
                Instant::now() < deadline,
                "scripts/board-sim printed no address in {START:?}"
            );
        };
        Some(Self {
            child,
            port,
            console,
        })
    }

    fn signal(&self, signal: &str) {
        let _ = Command::new("kill")
            .args([signal, "--", &format!("-{}", self.child.id())])
            .stderr(Stdio::null())
            .status();
    }
}

impl Drop for BoardSim {
    fn drop(&mut self) {
        if thread::panicking() {
            // A failed test shows what the launcher and the board's console said.
            eprintln!(
                "scripts/board-sim said:\n{}",
                self.console.lock().map(|c| c.clone()).unwrap_or_default()
            );
        }
        // SIGTERM: the launcher's trap stops QEMU; SIGKILL to the group if it lingers.
        self.signal("-TERM");
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            thread::sleep(Duration::from_millis(20));
        }
        self.signal("-KILL");
        let _ = self.child.wait();
    }
}
