//! Link rules: for each cell next to a wall, a solid cell or a non-periodic edge, which of its
//! incoming populations replace streaming, and how. Built once when the geometry changes; the
//! step kernel streams every cell as if the box were periodic and then recomputes these cells.

use super::{Edge, EdgeKind, Edges};
use crate::stencil::{CX, CY, OPPOSITE, W};

/// Rule code (3 bits per direction): plain streaming.
pub(crate) const STREAM: u32 = 0;
/// Rule code: half-way bounce-back at rest (solid neighbour or [`EdgeKind::Wall`]).
pub(crate) const BOUNCE: u32 = 1;
/// Rule codes `EDGE0 + e`: the rule of edge `e` (moving wall, velocity or pressure).
pub(crate) const EDGE0: u32 = 2;
/// Flag of a solid cell (not updated; its populations are kept).
pub(crate) const SOLID: u32 = 1 << 31;

/// The link rules of a lattice geometry.
#[derive(Clone, Debug)]
pub(crate) struct Links {
    pub nx: usize,
    pub ny: usize,
    /// Per cell: 3 bits per direction (bits 3q..3q+3), plus [`SOLID`].
    pub codes: Vec<u32>,
    /// The cells with a non-zero code, in index order: (cell, code).
    pub fixups: Vec<(u32, u32)>,
    /// `fixups[row_start[j]..row_start[j + 1]]` are the fix-up cells of row j.
    pub row_start: Vec<u32>,
    pub edges: Edges,
    /// Velocity imposed along each edge (indexed by [`Edge::index`]), per cell along it.
    pub edge_u: [Vec<[f64; 2]>; 4],
    /// Reference density used by moving-wall and velocity rules.
    pub rho0: f64,
}

impl Links {
    /// Builds the rules for these edges and solid mask (`solid.len() == nx * ny`).
    pub fn new(nx: usize, ny: usize, edges: Edges, solid: &[bool], rho0: f64) -> Self {
        let n = nx * ny;
        let mut codes = vec![0u32; n];
        for j in 0..ny {
            for i in 0..nx {
                let cell = i + nx * j;
                if solid[cell] {
                    codes[cell] = SOLID;
                    continue;
                }
                let mut code = 0u32;
                for q in 1..9 {
                    let rule = link_rule(nx, ny, &edges, solid, i, j, q);
                    code |= rule << (3 * q);
                }
                codes[cell] = code;
            }
        }
        let mut fixups = Vec::new();
        let mut row_start = Vec::with_capacity(ny + 1);
        for j in 0..ny {
            row_start.push(fixups.len() as u32);
            for i in 0..nx {
                let cell = i + nx * j;
                if codes[cell] != 0 {
                    fixups.push((cell as u32, codes[cell]));
                }
            }
        }
        row_start.push(fixups.len() as u32);
        let edge_u = Edge::ALL.map(|e| {
            let len = match e {
                Edge::Left | Edge::Right => ny,
                Edge::Bottom | Edge::Top => nx,
            };
            (0..len).map(|s| edges.velocity_at(e, s, len)).collect()
        });
        Self {
            nx,
            ny,
            codes,
            fixups,
            row_start,
            edges,
            edge_u,
            rho0,
        }
    }

    /// The cell that direction q of cell (i, j) streams from, with periodic wrap in both
    /// directions (the kernel's fast path).
    #[inline(always)]
    pub fn wrapped_source(&self, i: usize, j: usize, q: usize) -> usize {
        let si = wrap(i, CX[q], self.nx);
        let sj = wrap(j, CY[q], self.ny);
        si + self.nx * sj
    }

    /// The pulled (pre-collision) populations of fluid cell (i, j) with code `code`, read from the
    /// post-collision buffer `src` (`f[q * n + cell]`).
    #[inline]
    pub fn pulled(&self, src: &[f64], i: usize, j: usize, code: u32) -> [f64; 9] {
        let n = self.nx * self.ny;
        self.pulled_with(|q, cell| src[q * n + cell], i, j, code)
    }

    /// [`Links::pulled`] with the post-collision value of direction q at a cell given by
    /// `get(q, cell)` (flat cell index): the same operations in the same order, so the same
    /// bits, from any storage that holds the cell and its neighbours' rows (the fused step
    /// reads the rows it has just written).
    #[inline(always)]
    pub fn pulled_with(
        &self,
        get: impl Fn(usize, usize) -> f64,
        i: usize,
        j: usize,
        code: u32,
    ) -> [f64; 9] {
        let cell = i + self.nx * j;
        let mut f = [0.0; 9];
        f[0] = get(0, cell);
        for q in 1..9 {
            let rule = rule(code, q);
            f[q] = match rule {
                STREAM => get(q, self.wrapped_source(i, j, q)),
                _ => self.rule_value(rule, q, i, j, |p| get(p, cell)),
            };
        }
        f
    }

    /// The pulled value of incoming direction q at fluid cell (i, j) under the non-streaming
    /// rule `rule` ([`BOUNCE`] or an edge's), from the cell's own post-collision populations,
    /// `own(p)` for direction p. Every such rule reads the cell alone, so the in-place kernel
    /// ([`crate::inplace`]) applies it right after the cell's collision.
    #[inline(always)]
    pub fn rule_value(
        &self,
        rule: u32,
        q: usize,
        i: usize,
        j: usize,
        own: impl Fn(usize) -> f64,
    ) -> f64 {
        let reflected = own(OPPOSITE[q]);
        if rule == BOUNCE {
            return reflected;
        }
        let e = (rule - EDGE0) as usize;
        match self.edges.get(Edge::ALL[e]) {
            EdgeKind::Pressure { rho } => {
                let (ux, uy) = own_velocity(own);
                let cu = f64::from(CX[q]) * ux + f64::from(CY[q]) * uy;
                -reflected + 2.0 * W[q] * rho * (1.0 + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy))
            }
            _ => {
                let s = if e < 2 { j } else { i };
                let u = self.edge_u[e][s];
                let cu = f64::from(CX[q]) * u[0] + f64::from(CY[q]) * u[1];
                reflected + 6.0 * W[q] * self.rho0 * cu
            }
        }
    }

    /// Inverse of [`Links::pulled`] for initialisation: stores `f` (the wanted pre-collision
    /// populations of fluid cell (i, j)) into the post-collision buffer `dst`, such that the
    /// next pull yields `f`. `u` is the cell's velocity (used by pressure edges).
    pub fn unpull(
        &self,
        dst: &mut [f64],
        i: usize,
        j: usize,
        code: u32,
        f: &[f64; 9],
        u: [f64; 2],
    ) {
        let n = self.nx * self.ny;
        let cell = i + self.nx * j;
        dst[cell] = f[0];
        for q in 1..9 {
            let rule = rule(code, q);
            let o = OPPOSITE[q];
            match rule {
                STREAM => dst[q * n + self.wrapped_source(i, j, q)] = f[q],
                BOUNCE => dst[o * n + cell] = f[q],
                _ => {
                    let e = (rule - EDGE0) as usize;
                    dst[o * n + cell] = match self.edges.get(Edge::ALL[e]) {
                        EdgeKind::Pressure { rho } => {
                            let cu = f64::from(CX[q]) * u[0] + f64::from(CY[q]) * u[1];
                            2.0 * W[q]
                                * rho
                                * (1.0 + 4.5 * cu * cu - 1.5 * (u[0] * u[0] + u[1] * u[1]))
                                - f[q]
                        }
                        _ => {
                            let s = if e < 2 { j } else { i };
                            let uw = self.edge_u[e][s];
                            let cu = f64::from(CX[q]) * uw[0] + f64::from(CY[q]) * uw[1];
                            f[q] - 6.0 * W[q] * self.rho0 * cu
                        }
                    };
                }
            }
        }
    }
}

/// Velocity Σ f* c / Σ f* of a cell's stored populations, `get(q)` the value of direction q.
#[inline(always)]
fn own_velocity(get: impl Fn(usize) -> f64) -> (f64, f64) {
    let (mut rho, mut jx, mut jy) = (0.0, 0.0, 0.0);
    for q in 0..9 {
        let v = get(q);
        rho += v;
        jx += v * f64::from(CX[q]);
        jy += v * f64::from(CY[q]);
    }
    (jx / rho, jy / rho)
}

/// The rule code of incoming direction q in a cell's code.
#[inline(always)]
pub(crate) fn rule(code: u32, q: usize) -> u32 {
    (code >> (3 * q)) & 7
}

/// (i − c) mod len for c ∈ {−1, 0, 1}.
#[inline(always)]
pub(crate) fn wrap(i: usize, c: i32, len: usize) -> usize {
    match c {
        1 => {
            if i == 0 {
                len - 1
            } else {
                i - 1
            }
        }
        -1 => {
            if i + 1 == len {
                0
            } else {
                i + 1
            }
        }
        _ => i,
    }
}

/// The rule of incoming direction q at fluid cell (i, j).
fn link_rule(
    nx: usize,
    ny: usize,
    edges: &Edges,
    solid: &[bool],
    i: usize,
    j: usize,
    q: usize,
) -> u32 {
    let si = i as i64 - i64::from(CX[q]);
    let sj = j as i64 - i64::from(CY[q]);
    let x_edge = if si < 0 {
        Some(Edge::Left)
    } else if si >= nx as i64 {
        Some(Edge::Right)
    } else {
        None
    };
    let y_edge = if sj < 0 {
        Some(Edge::Bottom)
    } else if sj >= ny as i64 {
        Some(Edge::Top)
    } else {
        None
    };
    let crossed = |e: Option<Edge>| e.filter(|e| !edges.get(*e).is_periodic());
    let edge = match (crossed(x_edge), crossed(y_edge)) {
        (None, None) => None,
        (Some(a), None) => Some(a),
        (None, Some(b)) => Some(b),
        (Some(a), Some(b)) => {
            if edges.get(a).rank() > edges.get(b).rank() {
                Some(a)
            } else {
                Some(b)
            }
        }
    };
    match edge {
        Some(e) => match edges.get(e) {
            EdgeKind::Wall => BOUNCE,
            _ => EDGE0 + e.index() as u32,
        },
        None => {
            let wi = si.rem_euclid(nx as i64) as usize;
            let wj = sj.rem_euclid(ny as i64) as usize;
            if solid[wi + nx * wj] { BOUNCE } else { STREAM }
        }
    }
}
