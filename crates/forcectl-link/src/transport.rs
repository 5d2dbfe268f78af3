//! UDP with one peer: a socket bound to exactly the address it is given
//! that takes datagrams only from the configured peer (others are dropped
//! and counted, never read).

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::time::Instant;

/// Largest datagram read, bytes (longer ones are cut and then refused by
/// the decoders).
pub const MAX_DATAGRAM: usize = 8192;

/// A UDP socket talking to one peer.
#[derive(Debug)]
pub struct Peer {
    socket: UdpSocket,
    peer: SocketAddr,
    buf: Box<[u8; MAX_DATAGRAM]>,
    len: usize,
    /// Datagrams from other senders, dropped.
    pub strangers: u64,
}

impl Peer {
    /// Binds `local` (exactly: no wildcard is added) to talk to `peer`.
    pub fn bind(local: SocketAddr, peer: SocketAddr) -> io::Result<Self> {
        let socket = UdpSocket::bind(local)?;
        Ok(Self { socket, peer, buf: Box::new([0; MAX_DATAGRAM]), len: 0, strangers: 0 })
    }

    /// The bound address.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The peer.
    pub fn peer(&self) -> SocketAddr {
        self.peer
    }

    /// Sets the peer (a sensor answering whoever asked, the emulator's side).
    pub fn set_peer(&mut self, peer: SocketAddr) {
        self.peer = peer;
    }

    /// Waits until `deadline` for a datagram from the peer: `Ok(true)` with
    /// it in [`data`](Self::data), `Ok(false)` when the deadline passed (a
    /// deadline already past reads what is waiting without blocking). With
    /// `any_sender`, takes the first datagram from anyone and makes its
    /// sender the peer.
    pub fn recv_until(&mut self, deadline: Instant, any_sender: bool) -> io::Result<bool> {
        // Each pass either returns, or drops one stranger's datagram; a
        // flood of strangers ends at the deadline or after this many.
        for _ in 0..100_000 {
            let now = Instant::now();
            let waiting = now < deadline;
            if waiting {
                self.socket.set_nonblocking(false)?;
                self.socket.set_read_timeout(Some(deadline - now))?;
            } else {
                self.socket.set_nonblocking(true)?;
            }
            let got = self.socket.recv_from(&mut self.buf[..]);
            match got {
                Ok((n, from)) if from == self.peer || any_sender => {
                    self.peer = from;
                    self.len = n;
                    return Ok(true);
                }
                Ok(_) => self.strangers += 1,
                Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {
                    return Ok(false);
                }
                // A previous send to a closed port (ICMP unreachable) shows
                // up on the next receive on some systems: not this datagram.
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => {}
                Err(e) => return Err(e),
            }
        }
        Ok(false)
    }

    /// The datagram last received.
    pub fn data(&self) -> &[u8] {
        &self.buf[..self.len]
    }

    /// Sends `bytes` to the peer.
    pub fn send(&self, bytes: &[u8]) -> io::Result<()> {
        match self.socket.send_to(bytes, self.peer) {
            Ok(_) => Ok(()),
            // Nobody listens yet (ICMP port unreachable from an earlier send).
            Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => Ok(()),
            Err(e) => Err(e),
        }
    }
}
