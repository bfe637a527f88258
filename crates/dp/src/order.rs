//! Sweep orders: the row-major orders with some axes reversed that fast
//! sweeping cycles through ([`fast_sweep_orders`], [`axis_order`]), and
//! visiting the nodes of a sweep in order ([`for_each_node`]).

use grid::Grid;

/// The fast-sweeping orders (Zhao 2005) when some mode has no sweep key
/// (`unkeyed`): the 2^d orderings that reverse a subset of the axes, in 2-D
/// and up and while they fit in memory; empty otherwise.
pub(crate) fn fast_sweep_orders(grid: &Grid, unkeyed: bool) -> Vec<Vec<u32>> {
    let d = grid.dim();
    let n = grid.len();
    let n_orders = 1usize << d;
    if unkeyed && d >= 2 && n_orders * n <= 1 << 26 {
        (0..n_orders).map(|mask| axis_order(grid, mask)).collect()
    } else {
        Vec::new()
    }
}

/// Node order of a row-major sweep with the axes in `mask` reversed.
fn axis_order(grid: &Grid, mask: usize) -> Vec<u32> {
    let d = grid.dim();
    let lens: Vec<usize> = grid.axes().iter().map(|a| a.len()).collect();
    let mut idx = vec![0usize; d];
    let mut out = Vec::with_capacity(grid.len());
    loop {
        let node: usize = (0..d)
            .map(|k| {
                let i = if mask >> k & 1 == 1 { lens[k] - 1 - idx[k] } else { idx[k] };
                i * grid.strides()[k]
            })
            .sum();
        out.push(node as u32);
        let mut k = d;
        loop {
            if k == 0 {
                return out;
            }
            k -= 1;
            idx[k] += 1;
            if idx[k] < lens[k] {
                break;
            }
            idx[k] = 0;
        }
    }
}

/// Call `visit` on every node in `order`, or in natural order (backward
/// when `reverse`) if `order` is `None`; stops at the first error.
#[inline(always)]
pub(crate) fn for_each_node<E>(
    order: Option<&[u32]>,
    reverse: bool,
    n: usize,
    mut visit: impl FnMut(usize) -> Result<(), E>,
) -> Result<(), E> {
    match (order, reverse) {
        (Some(o), _) => {
            for &node in o {
                visit(node as usize)?;
            }
        }
        (None, false) => {
            for node in 0..n {
                visit(node)?;
            }
        }
        (None, true) => {
            for node in (0..n).rev() {
                visit(node)?;
            }
        }
    }
    Ok(())
}
