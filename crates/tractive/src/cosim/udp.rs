//! UDP transport (`std::net::UdpSocket`), one frame per datagram: a slave process listens
//! ([`UdpTransport::listen`]) and answers whoever sent the last request; the master's proxy
//! connects ([`UdpTransport::connect`]) from an ephemeral port. On loopback a datagram is not
//! lost in practice; a lost one shows as a timeout (an error, never a hang). When nothing listens,
//! the kernel's ICMP "port unreachable" reaches the connected socket as `ConnectionRefused` and
//! is reported at once.

use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use super::frame::MAX_FRAME_BYTES;
use super::transport::{Transport, TransportError};

/// A UDP socket carrying frames.
#[derive(Debug)]
pub struct UdpTransport {
    socket: UdpSocket,
    /// Where replies go: the connected peer (client) or the last sender (server).
    peer: Option<SocketAddr>,
    connected: bool,
    timeout: Option<Duration>,
    scratch: Vec<u8>,
}

fn io(peer: String, e: std::io::Error) -> TransportError {
    TransportError::Io { peer, message: e.to_string() }
}

impl UdpTransport {
    /// Binds `addr` (`127.0.0.1:0` for any free port) to serve a slave.
    pub fn listen(addr: &str) -> Result<Self, TransportError> {
        let socket = UdpSocket::bind(addr).map_err(|e| io(format!("udp {addr}"), e))?;
        Ok(Self {
            socket,
            peer: None,
            connected: false,
            timeout: None,
            scratch: vec![0; MAX_FRAME_BYTES + 1],
        })
    }

    /// Connects to a slave listening at `addr`.
    pub fn connect(addr: &str) -> Result<Self, TransportError> {
        let shown = format!("udp {addr}");
        let target: SocketAddr = addr.parse().map_err(|e| TransportError::Io {
            peer: shown.clone(),
            message: format!("not an address `ip:port`: {e}"),
        })?;
        let local = if target.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" };
        let socket = UdpSocket::bind(local).map_err(|e| io(shown.clone(), e))?;
        socket.connect(target).map_err(|e| io(shown, e))?;
        Ok(Self {
            socket,
            peer: Some(target),
            connected: true,
            timeout: None,
            scratch: vec![0; MAX_FRAME_BYTES + 1],
        })
    }

    /// The local address (the port a listener got).
    pub fn local_addr(&self) -> Result<SocketAddr, TransportError> {
        self.socket.local_addr().map_err(|e| io(self.peer(), e))
    }
}

impl Transport for UdpTransport {
    fn send(&mut self, frame: &[u8]) -> Result<(), TransportError> {
        let r = match (self.connected, self.peer) {
            (true, _) => self.socket.send(frame),
            (false, Some(p)) => self.socket.send_to(frame, p),
            (false, None) => {
                return Err(TransportError::Closed {
                    peer: self.peer(),
                    message: "no request received yet".into(),
                });
            }
        };
        match r {
            Ok(n) if n == frame.len() => Ok(()),
            Ok(n) => Err(TransportError::Io {
                peer: self.peer(),
                message: format!("sent {n} of {} bytes", frame.len()),
            }),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => Err(refused(self.peer())),
            Err(e) => Err(io(self.peer(), e)),
        }
    }

    fn recv(&mut self, buf: &mut Vec<u8>, timeout: Duration) -> Result<(), TransportError> {
        let t = timeout.max(Duration::from_micros(1));
        if self.timeout != Some(t) {
            self.socket.set_read_timeout(Some(t)).map_err(|e| io(self.peer(), e))?;
            self.timeout = Some(t);
        }
        let r = if self.connected {
            self.socket.recv(&mut self.scratch).map(|n| (n, self.peer))
        } else {
            self.socket.recv_from(&mut self.scratch).map(|(n, a)| (n, Some(a)))
        };
        match r {
            Ok((n, from)) => {
                self.peer = from;
                buf.clear();
                buf.extend_from_slice(&self.scratch[..n]);
                Ok(())
            }
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
                Err(TransportError::Timeout { peer: self.peer(), waited_s: timeout.as_secs_f64() })
            }
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => Err(refused(self.peer())),
            Err(e) => Err(io(self.peer(), e)),
        }
    }

    fn peer(&self) -> String {
        match self.peer {
            Some(p) => format!("udp {p}"),
            None => "udp (no peer yet)".into(),
        }
    }
}

fn refused(peer: String) -> TransportError {
    TransportError::Closed {
        peer,
        message: "nothing is listening there (connection refused): start the slave first (`tractive xil slave --listen …`)"
            .into(),
    }
}
