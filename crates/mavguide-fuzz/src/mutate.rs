//! The seeded mutator: new inputs from the corpus by byte-level edits (flips, inserts, deletes,
//! duplicated and swapped ranges, splices of two inputs, numbers and format tokens written in),
//! a few stacked per input. Deterministic: the same seed and pool give the same inputs.

/// SplitMix64: small, fast, and good enough to drive mutations; seeded, never from a clock.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// True with probability `1 / n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }

    /// A length for an edit: usually a few bytes, sometimes many (`max` > 0).
    fn len(&mut self, max: usize) -> usize {
        let cap = if self.one_in(8) { max } else { max.min(8) };
        1 + self.below(cap.max(1))
    }
}

/// Bytes that mean something to some format: quotes, brackets, separators, line ends.
const SPECIAL_BYTES: &[u8] = b"\0\x7f\x80\xff\"'<>/=,;:[]{}()\n\r\t #.-+eE0919\\&";

/// Numbers that find edges: zero and its sign, extremes, non-finite spellings, long digit runs.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "0.5",
    "1e308",
    "-1e308",
    "1e309",
    "5e-324",
    "1e-320",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "180",
    "-180",
    "90.0000001",
    "360",
    "4294967296",
    "9223372036854775808",
    "-9223372036854775809",
    "99999999999999999999999999999",
    "0.000000000000000000000000001",
];

/// Makes inputs no longer than `max_len` from a base input, a second one to splice with, and
/// the target's dictionary of format tokens.
#[derive(Clone, Debug)]
pub struct Mutator {
    rng: Rng,
    max_len: usize,
}

impl Mutator {
    /// A mutator driven by `seed`, making inputs of at most `max_len` bytes.
    pub fn new(seed: u64, max_len: usize) -> Self {
        Mutator {
            rng: Rng::new(seed),
            max_len,
        }
    }

    /// The generator, for callers choosing what to mutate.
    pub fn rng(&mut self) -> &mut Rng {
        &mut self.rng
    }

    /// `len` fresh random bytes in `out`: the raw material of `arbitrary`-structured inputs.
    pub fn fresh(&mut self, out: &mut Vec<u8>) {
        out.clear();
        let len = self.rng.below(self.max_len.min(4096) + 1);
        out.extend((0..len).map(|_| self.rng.next_u64() as u8));
    }

    /// Writes into `out` a mutation of `base`: one to four edits stacked, `other` the
    /// splice partner and `dict` the tokens of the target's format.
    pub fn mutate(&mut self, base: &[u8], other: &[u8], dict: &[&str], out: &mut Vec<u8>) {
        out.clear();
        out.extend_from_slice(base);
        let edits = 1 + self.rng.below(4);
        for _ in 0..edits {
            self.edit(other, dict, out);
        }
        out.truncate(self.max_len);
    }

    fn edit(&mut self, other: &[u8], dict: &[&str], out: &mut Vec<u8>) {
        let r = &mut self.rng;
        let n = out.len();
        let at = r.below(n + 1);
        match r.below(12) {
            // Flip one bit.
            0 if n > 0 => {
                let i = r.below(n);
                out[i] ^= 1 << r.below(8);
            }
            // A random byte, or one that means something to some format.
            1 if n > 0 => {
                let i = r.below(n);
                out[i] = if r.one_in(2) {
                    r.next_u64() as u8
                } else {
                    SPECIAL_BYTES[r.below(SPECIAL_BYTES.len())]
                };
            }
            // Insert random bytes.
            2 => {
                let k = r.len(32);
                let bytes: Vec<u8> = (0..k).map(|_| r.next_u64() as u8).collect();
                splice_in(out, at, &bytes);
            }
            // Delete a range.
            3 if n > 0 => {
                let i = r.below(n);
                let k = r.len(n - i).min(n - i);
                out.drain(i..i + k);
            }
            // Duplicate a range (repeated elements, deep nesting).
            4 if n > 0 => {
                let i = r.below(n);
                let k = r.len(n - i).min(n - i);
                let copy = out[i..i + k].to_vec();
                let most = if r.one_in(16) { 64 } else { 2 };
                let times = 1 + r.below(most);
                for _ in 0..times {
                    splice_in(out, at.min(out.len()), &copy);
                }
            }
            // Splice: this input's head with the other's tail.
            5 if !other.is_empty() => {
                let cut = r.below(other.len());
                out.truncate(at);
                out.extend_from_slice(&other[cut..]);
            }
            // Insert a range of the other input.
            6 if !other.is_empty() => {
                let i = r.below(other.len());
                let k = r.len(other.len() - i).min(other.len() - i);
                splice_in(out, at, &other[i..i + k]);
            }
            // Write in a token of the format.
            7 | 8 if !dict.is_empty() => {
                let t = dict[r.below(dict.len())].as_bytes();
                splice_in(out, at, t);
            }
            // Replace a number with one that finds edges.
            9 | 10 => {
                let t = NUMBERS[r.below(NUMBERS.len())].as_bytes();
                match number_at(out, r.below(n + 1)) {
                    Some((i, j)) => {
                        out.splice(i..j, t.iter().copied());
                    }
                    None => splice_in(out, at, t),
                }
            }
            // Truncate (a cut-off file).
            11 if n > 0 => out.truncate(r.below(n)),
            // The edit needed something the input lacks: insert a byte instead.
            _ => splice_in(out, at, &[SPECIAL_BYTES[r.below(SPECIAL_BYTES.len())]]),
        }
    }
}

fn splice_in(out: &mut Vec<u8>, at: usize, bytes: &[u8]) {
    out.splice(at..at, bytes.iter().copied());
}

/// The first run of number characters at or after `from`, as `start..end`.
fn number_at(bytes: &[u8], from: usize) -> Option<(usize, usize)> {
    let is_num = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E');
    let start = from + bytes.get(from..)?.iter().position(|b| b.is_ascii_digit())?;
    let start = (0..start)
        .rev()
        .take_while(|&i| is_num(bytes[i]))
        .last()
        .unwrap_or(start);
    let end = start + bytes[start..].iter().take_while(|&&b| is_num(b)).count();
    Some((start, end))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_makes_the_same_inputs_and_another_seed_others() {
        let run = |seed| {
            let mut m = Mutator::new(seed, 256);
            let mut out = Vec::new();
            (0..200)
                .map(|_| {
                    m.mutate(
                        b"{\"a\": [1, 2.5, -3]}",
                        b"<osm></osm>",
                        &["\"x\""],
                        &mut out,
                    );
                    out.clone()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }

    #[test]
    fn inputs_never_exceed_the_cap_and_edits_change_them() {
        let mut m = Mutator::new(1, 40);
        let mut out = Vec::new();
        let mut changed = 0;
        for _ in 0..2000 {
            m.mutate(&[b'a'; 30], b"0123456789", &["<tok>"], &mut out);
            assert!(out.len() <= 40);
            changed += usize::from(out[..] != [b'a'; 30]);
        }
        // Unchanged: a byte set to what it was, an insert cut off by the cap, ...
        assert!(changed > 1900, "{changed}");
        for _ in 0..2000 {
            m.mutate(&[b'a'; 40], b"0123456789", &[], &mut out);
            assert!(out.len() <= 40);
        }
    }

    #[test]
    fn a_number_is_found_whole() {
        assert_eq!(number_at(b"x = -12.5e3,", 0), Some((4, 11)));
        assert_eq!(number_at(b"x = -12.5e3,", 7), Some((4, 11)));
        assert_eq!(number_at(b"no digits", 0), None);
    }
}
