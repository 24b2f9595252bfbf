//! A TCP proxy between the host and the QEMU board that harms the bytes on demand: each way
//! it flips one bit of one byte in `flip_every`, and drops one byte in `drop_every`, at
//! positions drawn from a seeded generator (the project's SplitMix64).

use std::{
    io::{Read, Write},
    net::{Shutdown, TcpListener, TcpStream},
    sync::{
        Arc,
        atomic::{AtomicBool, AtomicU64, Ordering},
    },
    thread,
    time::Duration,
};
use twinworm::plant::SplitMix64;

/// How the proxy treats the bytes of one direction.
#[derive(Debug, Default)]
pub struct Rates {
    /// On average one bit flipped per this many bytes (0: none).
    pub flip_every: AtomicU64,
    /// On average one byte dropped per this many bytes (0: none).
    pub drop_every: AtomicU64,
    /// Bytes flipped and dropped so far.
    pub flipped: AtomicU64,
    pub dropped: AtomicU64,
}

impl Rates {
    /// From now on, one bit flipped in `flip_every` bytes and one byte dropped in
    /// `drop_every` (0: none).
    pub fn set(&self, flip_every: u64, drop_every: u64) {
        self.flip_every.store(flip_every, Ordering::Relaxed);
        self.drop_every.store(drop_every, Ordering::Relaxed);
    }

    /// Bytes flipped and dropped so far.
    pub fn harmed(&self) -> (u64, u64) {
        (
            self.flipped.load(Ordering::Relaxed),
            self.dropped.load(Ordering::Relaxed),
        )
    }
}

/// How the proxy treats the bytes, each way.
#[derive(Debug, Default)]
pub struct Harm {
    pub to_board: Rates,
    pub from_board: Rates,
}

impl Harm {
    /// Lets every byte through unharmed from now on.
    pub fn heal(&self) {
        self.to_board.set(0, 0);
        self.from_board.set(0, 0);
    }
}

/// A proxy on a free loopback port to `upstream` (`127.0.0.1:PORT`); each host connection
/// gets its own connection upstream.
pub struct Proxy {
    /// The address to give `--port`.
    pub port: String,
    /// What it does to the bytes.
    pub harm: Arc<Harm>,
    stop: Arc<AtomicBool>,
}

impl Proxy {
    pub fn start(upstream: &str) -> Self {
        let upstream = upstream
            .strip_prefix("tcp:")
            .expect("a tcp: address")
            .to_string();
        let listener = TcpListener::bind("127.0.0.1:0").expect("a loopback port");
        let port = format!("tcp:{}", listener.local_addr().expect("bound"));
        listener.set_nonblocking(true).expect("non-blocking");
        let harm = Arc::new(Harm::default());
        let stop = Arc::new(AtomicBool::new(false));
        let (h, s) = (Arc::clone(&harm), Arc::clone(&stop));
        thread::spawn(move || {
            let mut seed = 1;
            while !s.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((host, _)) => {
                        let Ok(board) = TcpStream::connect(&upstream) else {
                            continue;
                        };
                        seed += 2;
                        pump(&host, &board, &h, |h| &h.to_board, &s, seed);
                        pump(&board, &host, &h, |h| &h.from_board, &s, seed + 1);
                    }
                    Err(_) => thread::sleep(Duration::from_millis(10)),
                }
            }
        });
        Self { port, harm, stop }
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Copies `from` to `to` in a thread, harming the bytes as `way` of `harm` says, until
/// either side closes (then both are shut down, as a cable pulled at one end).
fn pump(
    from: &TcpStream,
    to: &TcpStream,
    harm: &Arc<Harm>,
    way: fn(&Harm) -> &Rates,
    stop: &Arc<AtomicBool>,
    seed: u64,
) {
    let (Ok(mut from), Ok(mut to)) = (from.try_clone(), to.try_clone()) else {
        return;
    };
    let (harm, stop) = (Arc::clone(harm), Arc::clone(stop));
    thread::spawn(move || {
        let mut rng = SplitMix64::new(seed);
        let mut buf = [0u8; 4096];
        let _ = from.set_read_timeout(Some(Duration::from_millis(50)));
        while !stop.load(Ordering::Relaxed) {
            let n = match from.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    continue;
                }
                Err(_) => break,
            };
            let rates = way(&harm);
            let (flip, drop) = (
                rates.flip_every.load(Ordering::Relaxed),
                rates.drop_every.load(Ordering::Relaxed),
            );
            let mut out = Vec::with_capacity(n);
            for &byte in &buf[..n] {
                if drop > 0 && rng.next_u64().is_multiple_of(drop) {
                    rates.dropped.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                if flip > 0 && rng.next_u64().is_multiple_of(flip) {
                    rates.flipped.fetch_add(1, Ordering::Relaxed);
                    out.push(byte ^ (1 << (rng.next_u64() % 8)));
                } else {
                    out.push(byte);
                }
            }
            if to.write_all(&out).is_err() {
                break;
            }
        }
        let _ = from.shutdown(Shutdown::Both);
        let _ = to.shutdown(Shutdown::Both);
    });
}
