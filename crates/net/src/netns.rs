//! Network namespaces for real partitions, made with iproute2 (`ip netns`, `ip link`; root):
//! one namespace per process of a team, each joined by a veth pair to one bridge in a
//! namespace of its own. Addresses live only on those namespaces (in [`SUBNET`], a range
//! reserved for network tests), there is no route out of them, and everything made here is
//! removed when the [`Namespaces`] is dropped. A partition takes a member's port on the
//! bridge down ([`Namespaces::set_link`]) and brings it back.

use std::net::Ipv4Addr;
use std::process::{Command, Stdio};

use crate::NetError;

/// The addresses the members get: 198.18.0.0/16 (RFC 2544's benchmarking range).
pub const SUBNET: (Ipv4Addr, u8) = (Ipv4Addr::new(198, 18, 0, 0), 16);

/// The most namespaces one team may make (one per process).
pub const MAX_MEMBERS: usize = 4_000;

/// The port every member listens on, on its own address.
pub const PORT: u16 = 7447;

/// The namespaces of one team: `<tag>br` (the bridge `br0`) and `<tag>p<i>` per member,
/// `<tag>` of the launcher's process id. Dropping it removes them all (a namespace's veth
/// ends go with it).
#[derive(Debug)]
pub struct Namespaces {
    tag: String,
    made: Vec<String>,
    members: usize,
}

impl Namespaces {
    /// Makes the bridge and `members` namespaces, each with its address ([`address`]) on a
    /// veth `eth0` joined to the bridge, loopback up, no other route.
    ///
    /// # Errors
    /// [`NetError::Unavailable`] when namespaces cannot be made (not root, no iproute2), with
    /// what `ip` said; [`NetError::InvalidParameter`] for more than [`MAX_MEMBERS`]. What was
    /// made before a failure is removed.
    pub fn create(members: usize) -> Result<Self, NetError> {
        if members > MAX_MEMBERS {
            return Err(NetError::InvalidParameter {
                name: "namespaces",
                reason: format!("{members} processes: at most {MAX_MEMBERS}"),
            });
        }
        let tag = format!("frta{}", std::process::id());
        let mut ns = Namespaces {
            tag,
            made: Vec::new(),
            members,
        };
        // A namespace left by an earlier launcher of the same process id (its pid reused).
        ns.remove_stale();
        let bridge = ns.bridge();
        ns.add_namespace(&bridge)?;
        ip(&["-n", &bridge, "link", "add", "br0", "type", "bridge"])?;
        ip(&["-n", &bridge, "link", "set", "br0", "up"])?;
        for i in 0..members {
            ns.add_member(i)?;
        }
        Ok(ns)
    }

    /// The namespace of member `i`.
    #[must_use]
    pub fn name(&self, i: usize) -> String {
        format!("{}p{i}", self.tag)
    }

    /// How many members.
    #[must_use]
    pub fn members(&self) -> usize {
        self.members
    }

    fn bridge(&self) -> String {
        format!("{}br", self.tag)
    }

    fn add_namespace(&mut self, name: &str) -> Result<(), NetError> {
        ip(&["netns", "add", name])?;
        self.made.push(name.to_owned());
        Ok(())
    }

    fn add_member(&mut self, i: usize) -> Result<(), NetError> {
        let (ns, bridge, port) = (self.name(i), self.bridge(), format!("b{i}"));
        self.add_namespace(&ns)?;
        ip(&[
            "link", "add", "eth0", "netns", &ns, "type", "veth", "peer", "name", &port, "netns",
            &bridge,
        ])?;
        ip(&["-n", &bridge, "link", "set", &port, "master", "br0"])?;
        ip(&["-n", &bridge, "link", "set", &port, "up"])?;
        let addr = format!("{}/{}", address(i), SUBNET.1);
        ip(&["-n", &ns, "addr", "add", &addr, "dev", "eth0"])?;
        ip(&["-n", &ns, "link", "set", "eth0", "up"])?;
        ip(&["-n", &ns, "link", "set", "lo", "up"])
    }

    /// A command that runs `program` inside member `i`'s namespace (`ip netns exec`, which
    /// execs it: the child's process id is the program's).
    #[must_use]
    pub fn command(&self, i: usize, program: &std::path::Path) -> Command {
        let mut c = Command::new("ip");
        c.arg("netns").arg("exec").arg(self.name(i)).arg(program);
        c
    }

    /// Takes member `i`'s port on the bridge down (`up == false`: it is cut off from every
    /// other member) or brings it back.
    ///
    /// # Errors
    /// [`NetError::Unavailable`] when `ip` fails; [`NetError::InvalidParameter`] for a
    /// member that is not one.
    pub fn set_link(&self, i: usize, up: bool) -> Result<(), NetError> {
        if i >= self.members {
            return Err(NetError::InvalidParameter {
                name: "member",
                reason: format!("{i} of {} namespaces", self.members),
            });
        }
        let state = if up { "up" } else { "down" };
        ip(&["-n", &self.bridge(), "link", "set", &format!("b{i}"), state])
    }

    fn remove_stale(&self) {
        let Ok(out) = Command::new("ip").args(["netns", "list"]).output() else {
            return;
        };
        let text = String::from_utf8_lossy(&out.stdout);
        let ours = |n: &str| {
            n.strip_prefix(&self.tag)
                .is_some_and(|rest| rest == "br" || rest.strip_prefix('p').is_some_and(is_index))
        };
        for name in text.lines().filter_map(|l| l.split_whitespace().next()) {
            if ours(name) {
                let _ = ip(&["netns", "del", name]);
            }
        }
    }
}

fn is_index(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

impl Drop for Namespaces {
    fn drop(&mut self) {
        // Members first, the bridge last; deleting a namespace deletes its veth end, and the
        // pair goes with it.
        for name in self.made.iter().rev() {
            let _ = ip(&["netns", "del", name]);
        }
    }
}

/// The address of member `i`: [`SUBNET`]'s base plus 10 plus `i`.
#[must_use]
pub fn address(i: usize) -> Ipv4Addr {
    let base = u32::from(SUBNET.0);
    // MAX_MEMBERS keeps this inside the /16.
    Ipv4Addr::from(base + 10 + (i.min(MAX_MEMBERS) as u32))
}

/// Runs `ip ARGS`, its failure one line: what `ip` said on stderr.
fn ip(args: &[&str]) -> Result<(), NetError> {
    let out = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| {
            NetError::Unavailable(format!(
                "network namespaces need iproute2: running `ip` failed: {e}"
            ))
        })?;
    if out.status.success() {
        return Ok(());
    }
    let said = String::from_utf8_lossy(&out.stderr);
    let said = said.lines().next().unwrap_or("").trim();
    Err(NetError::Unavailable(format!(
        "`ip {}` failed: {said} (network namespaces need root and iproute2)",
        args.join(" ")
    )))
}

#[cfg(test)]
mod tests {
    #[test]
    fn addresses_stay_in_the_subnet() {
        assert_eq!(super::address(0).to_string(), "198.18.0.10");
        assert_eq!(super::address(300).to_string(), "198.18.1.54");
        let last = u32::from(super::address(super::MAX_MEMBERS));
        assert!(last < u32::from(super::SUBNET.0) + (1 << 16) - 1);
        assert!(super::is_index("12") && !super::is_index("") && !super::is_index("1a"));
    }
}
