/// A dispatch size in workgroups, split so that no dimension passes the device limit.
///
/// Kernels launched with [`Grid::linear`] recover their linear workgroup index as
/// `wg.x + wg.y * nwg.x` (with `@builtin(num_workgroups) nwg`) and return when it is past the end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid(pub [u32; 3]);

/// WebGPU's default (and lavapipe's) maximum workgroups per dimension.
pub const MAX_GROUPS_PER_DIM: u32 = 65_535;

impl Grid {
    /// `groups` workgroups in one dimension, folded into x and y when over the limit.
    pub fn linear(groups: u64) -> Self {
        Self::linear_with_limit(groups, MAX_GROUPS_PER_DIM)
    }

    pub fn linear_with_limit(groups: u64, limit: u32) -> Self {
        let groups = groups.max(1);
        if groups <= limit as u64 {
            return Grid([groups as u32, 1, 1]);
        }
        let y = groups.div_ceil(limit as u64);
        let x = groups.div_ceil(y);
        Grid([x as u32, y as u32, 1])
    }

    /// Enough workgroups of `size` invocations to cover `items`.
    pub fn cover(items: u64, size: u32) -> Self {
        Self::linear(items.div_ceil(size as u64))
    }

    /// An explicit 3-D grid; callers keep each dimension within [`MAX_GROUPS_PER_DIM`].
    pub fn xyz(x: u32, y: u32, z: u32) -> Self {
        Grid([x.max(1), y.max(1), z.max(1)])
    }

    pub fn total(&self) -> u64 {
        self.0.iter().map(|&d| d as u64).product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_grids_cover_and_stay_within_limit() {
        for groups in [1u64, 7, 65_535, 65_536, 131_071, 1_000_000, 4_000_000_000] {
            let g = Grid::linear(groups);
            assert!(
                g.0.iter().all(|&d| d <= MAX_GROUPS_PER_DIM),
                "{groups}: {g:?}"
            );
            assert!(g.total() >= groups);
            // No more than one row of waste.
            assert!(g.total() - groups < g.0[0] as u64, "{groups}: {g:?}");
        }
    }
}
