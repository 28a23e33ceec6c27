//! The solver's two vertex numberings: the caller's ("input": the mesh's vertex ids, in
//! which every public array is given and returned) and the internal one (a breadth-first
//! order with fully constrained cells last, see [`crate::ordering`], in which the solver
//! stores and iterates every per-vertex buffer). Buffers in the internal numbering are
//! named `*_int` or documented so; this type is the only place that maps between them.

/// A permutation of `0..n` between the input and the internal numbering.
#[derive(Clone, Debug)]
pub(crate) struct Renumbering {
    /// The input vertex of each internal vertex (`input_of[internal] = input`).
    input_of: Vec<u32>,
    /// The internal vertex of each input vertex (`internal_of[input] = internal`).
    internal_of: Vec<u32>,
}

impl Renumbering {
    /// The renumbering whose internal vertex `k` is input vertex `order[k]` (`order`: a
    /// permutation of `0..n`).
    pub(crate) fn from_order(order: Vec<u32>) -> Self {
        let internal_of = crate::ordering::inverse(&order);
        Self {
            input_of: order,
            internal_of,
        }
    }

    /// Number of vertices n.
    pub(crate) fn len(&self) -> usize {
        self.input_of.len()
    }

    /// `input_of[internal] = input vertex` (n entries).
    pub(crate) fn input_of(&self) -> &[u32] {
        &self.input_of
    }

    /// `internal_of[input] = internal vertex` (n entries).
    pub(crate) fn internal_of(&self) -> &[u32] {
        &self.internal_of
    }

    /// The input vertex of internal vertex `v`.
    pub(crate) fn input_vertex(&self, v: u32) -> u32 {
        self.input_of[v as usize]
    }

    /// A per-vertex buffer in the input numbering (n entries) in the internal one.
    pub(crate) fn to_internal<T: Copy>(&self, input: &[T]) -> Vec<T> {
        self.input_of.iter().map(|&o| input[o as usize]).collect()
    }

    /// A per-vertex buffer in the internal numbering (n entries) in the input one.
    pub(crate) fn to_input<T: Copy + Default>(&self, internal: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); internal.len()];
        self.write_input(internal, &mut out);
        out
    }

    /// Writes the internal-numbering buffer `internal` into `input` (both n entries).
    pub(crate) fn write_input<T: Copy>(&self, internal: &[T], input: &mut [T]) {
        for (x, &o) in internal.iter().zip(&self.input_of) {
            input[o as usize] = *x;
        }
    }

    /// `(internal value, input value)` of every vertex, in internal order.
    pub(crate) fn pairs<'a, T>(
        &'a self,
        internal: &'a [T],
        input: &'a [T],
    ) -> impl Iterator<Item = (&'a T, &'a T)> + 'a {
        internal
            .iter()
            .zip(&self.input_of)
            .map(move |(x, &o)| (x, &input[o as usize]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_are_inverse_and_buffers_round_trip() {
        let r = Renumbering::from_order(vec![2, 0, 3, 1]);
        assert_eq!(r.internal_of(), &[1, 3, 0, 2]);
        let input = ['a', 'b', 'c', 'd'];
        let internal = r.to_internal(&input);
        assert_eq!(internal, vec!['c', 'a', 'd', 'b']);
        assert_eq!(r.to_input(&internal), input.to_vec());
        for v in 0..4u32 {
            assert_eq!(r.internal_of()[r.input_vertex(v) as usize], v);
        }
        let pairs: Vec<_> = r.pairs(&internal, &input).collect();
        assert!(pairs.iter().all(|(a, b)| a == b));
    }
}
