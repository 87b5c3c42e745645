//! One hash for every fingerprint of the project.

/// FNV-1a, 64 bits, over byte strings each closed by a separator: a fingerprint that is the
/// same on every platform and release (not for security), of an experiment
/// ([`crate::Experiment::fingerprint`]) or of a study's rows, so that shards of one run can be told
/// from shards of another.
///
/// ```
/// let mut f = frta_sim::Fingerprint::default();
/// f.add(b"ab");
/// f.add(b"c");
/// let mut g = frta_sim::Fingerprint::default();
/// g.add(b"a");
/// g.add(b"bc");
/// assert_ne!(f.hex(), g.hex()); // the separator tells the parts apart
/// assert_eq!(f.hex().len(), 16);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fingerprint(u64);

impl Default for Fingerprint {
    fn default() -> Self {
        Fingerprint(0xcbf2_9ce4_8422_2325)
    }
}

impl Fingerprint {
    /// Adds `bytes`, then a separator, so that ("ab", "c") and ("a", "bc") differ.
    pub fn add(&mut self, bytes: &[u8]) {
        for &b in bytes.iter().chain(&[0xff]) {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash.
    #[must_use]
    pub fn value(self) -> u64 {
        self.0
    }

    /// The hash as 16 lower-case hexadecimal digits.
    #[must_use]
    pub fn hex(self) -> String {
        format!("{:016x}", self.0)
    }
}

/// A [`std::hash::Hasher`] whose result does not change between Rust releases (std's
/// `DefaultHasher` promises no algorithm): each `write` is an [`add`](Fingerprint::add).
/// Integers are hashed in the machine's byte order and `usize` at its width, so a digest of
/// a value holding them is the same on every 64-bit little-endian machine.
impl std::hash::Hasher for Fingerprint {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        self.add(bytes);
    }
}
