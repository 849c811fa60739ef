//! Obstacle-aware steady advection–diffusion on a 2D finite-volume grid, solved with
//! faer's sparse LU. Our stand-in for the paper's Fluent CFD field (Sec. VI-B).
//!
//! # Equations
//! The steady, depth-averaged concentration `c(x, y)` of a point source of rate `q` at
//! `x_s` in a divergence-free wind `u` with turbulent diffusivity `D` and first-order
//! removal (decay, ventilation) rate `k` solves
//!
//! ```text
//! div(u c) - D lap(c) + k c = q delta(x - x_s)         in the fluid cells
//! n . (u c - D grad c) = 0                              on obstacle faces (no flux)
//! c = 0 on the domain edge              (Boundary::Zero: an absorbing far field), or
//! -D dc/dn = 0, inflow carries c = 0    (Boundary::Open: gas leaves only with the wind)
//! ```
//!
//! `q` is in concentration units x m^2/s (a 2D source, per unit depth). Cells are squares of
//! side `h`; each equation is the cell's flux balance (per unit depth):
//! `sum_faces [D (c_P - c_N) + F+ c_P + F- c_N] + k h^2 c_P = q [P is the source cell]`,
//! with `F` the outward volumetric face flux (m^2/s), `F+ = max(F, 0)`, `F- = min(F, 0)`
//! (first-order upwind advection: unconditionally bounded, so `c >= 0`, at the cost of a
//! numerical diffusion `|u| h / 2`). Obstacle faces carry no flux at all. Boundary faces use
//! the half-cell distance: `2 D c_P` for `Zero`.
//!
//! # Wind around obstacles
//! A uniform wind is not divergence free once obstacles block it, and a non-solenoidal wind
//! creates or destroys gas. The wind is therefore the discrete *potential flow* around the
//! obstacles: `u = grad(phi)` with `lap(phi) = 0` in the fluid, `dphi/dn = 0` on obstacle
//! faces and `phi = U . x` on the domain edge (`U` the far-field wind). Its face fluxes are
//! exactly divergence free cell by cell, so the scheme conserves mass: the source equals
//! decay plus boundary outflow to round-off ([`GridPlume::mass_balance`]).
//!
//! # Cost and reuse
//! Both systems share the 5-point sparsity pattern of the grid (obstacle and unreachable
//! cells become identity rows, keeping the pattern fixed), so a [`GridSolver`] computes the
//! symbolic LU analysis once per grid size and every [`GridSolver::solve`] only runs the
//! numeric factorisation(s) (one, or two with wind) and triangular solves. Factor once per
//! scene (obstacles and source are fixed for an episode), then each query is a masked
//! bilinear interpolation costing tens of nanoseconds.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use nalgebra::{Point3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_non_negative, check_point, check_positive};
use crate::field::{ConcentrationField, check_dt};
use crate::grid::{Grid2, ObstacleMask};

/// What happens at the edge of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// `c = 0` just outside the grid: gas diffuses out (an absorbing far field).
    Zero,
    /// No diffusive flux; gas leaves only where the wind blows out, inflowing air is clean.
    Open,
}

/// Parameters of the grid advection–diffusion solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridPlumeConfig {
    /// Source rate `q` (concentration units x m^2/s, per unit depth). Default 1.0.
    pub emission_rate: f64,
    /// Turbulent diffusivity `D` (m^2/s). Default 0.05 m^2/s (indoor turbulent mixing is
    /// 0.01–0.1 m^2/s; molecular diffusion of ethanol in air is 1.2e-5 m^2/s).
    pub diffusivity_m2ps: f64,
    /// First-order removal rate `k` (1/s): decay, ventilation, sensor-scale dilution.
    /// Default 0.02 1/s (decay length `sqrt(D / k)` = 1.58 m without wind).
    pub decay_rate_hz: f64,
    /// Far-field wind `U` (m/s, map frame); zero for pure diffusion. Default (0, 0).
    pub wind_mps: Vector2<f64>,
    /// Edge condition. Default [`Boundary::Open`].
    pub boundary: Boundary,
}

impl Default for GridPlumeConfig {
    fn default() -> Self {
        Self {
            emission_rate: 1.0,
            diffusivity_m2ps: 0.05,
            decay_rate_hz: 0.02,
            wind_mps: Vector2::zeros(),
            boundary: Boundary::Open,
        }
    }
}

impl GridPlumeConfig {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`PlumeError::NotPositive`] for a non-positive rate or diffusivity,
    /// [`PlumeError::Negative`] for a negative decay, [`PlumeError::InvalidWind`] for a
    /// non-finite wind.
    pub fn validate(&self) -> Result<()> {
        check_positive("emission_rate", self.emission_rate)?;
        check_positive("diffusivity_m2ps", self.diffusivity_m2ps)?;
        check_non_negative("decay_rate_hz", self.decay_rate_hz)?;
        if !(self.wind_mps.x.is_finite() && self.wind_mps.y.is_finite()) {
            return Err(PlumeError::InvalidWind {
                x_mps: self.wind_mps.x,
                y_mps: self.wind_mps.y,
            });
        }
        Ok(())
    }
}

/// Where the gas went, per unit depth (concentration units x m^2/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassBalance {
    /// Source rate `q`.
    pub source: f64,
    /// Removed by decay inside the domain, `sum k h^2 c`.
    pub decay: f64,
    /// Carried out through the domain edge (diffusion and advection).
    pub boundary_outflow: f64,
}

impl MassBalance {
    /// `(source - decay - outflow) / source`: zero for a conservative solution.
    #[must_use]
    pub fn relative_residual(&self) -> f64 {
        (self.source - self.decay - self.boundary_outflow) / self.source
    }
}

/// Symbolic LU analysis of the 5-point grid pattern, reusable for every scene on a grid of
/// the same size.
#[derive(Debug, Clone)]
pub struct GridSolver {
    grid: Grid2,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    /// `(row, col)` of every stored entry, in the order values are produced.
    entries: Vec<(usize, usize)>,
    /// For each cell: position in `entries` of its diagonal, then W, E, S, N (`usize::MAX`
    /// where the neighbour is outside the grid).
    slots: Vec<[usize; 5]>,
    symbolic_lu: SymbolicLu<usize>,
}

const NONE: usize = usize::MAX;

impl GridSolver {
    /// Builds the sparsity pattern of `grid` and its symbolic LU analysis (fill-reducing
    /// ordering and elimination structure). Costs most at large grids; do it once per grid size.
    ///
    /// # Errors
    /// [`PlumeError::Solver`] when faer rejects the pattern (out of memory).
    pub fn new(grid: Grid2) -> Result<Self> {
        let (nx, ny) = (grid.nx(), grid.ny());
        let mut entries = Vec::with_capacity(5 * grid.len());
        let mut slots = Vec::with_capacity(grid.len());
        for j in 0..ny {
            for i in 0..nx {
                let p = j * nx + i;
                let mut s = [NONE; 5];
                s[0] = entries.len();
                entries.push((p, p));
                let neighbours = [
                    (i > 0).then(|| p - 1),
                    (i + 1 < nx).then(|| p + 1),
                    (j > 0).then(|| p - nx),
                    (j + 1 < ny).then(|| p + nx),
                ];
                for (f, nb) in neighbours.into_iter().enumerate() {
                    if let Some(n) = nb {
                        s[f + 1] = entries.len();
                        entries.push((p, n));
                    }
                }
                slots.push(s);
            }
        }
        let pairs: Vec<Pair<usize, usize>> =
            entries.iter().map(|&(r, c)| Pair::new(r, c)).collect();
        let (symbolic, argsort) =
            SymbolicSparseColMat::try_new_from_indices(grid.len(), grid.len(), &pairs)
                .map_err(|e| PlumeError::Solver(format!("sparsity pattern: {e:?}")))?;
        let symbolic_lu = SymbolicLu::try_new(symbolic.as_ref())
            .map_err(|e| PlumeError::Solver(format!("symbolic LU: {e:?}")))?;
        Ok(Self {
            grid,
            symbolic,
            argsort,
            entries,
            slots,
            symbolic_lu,
        })
    }

    /// The grid this analysis is for.
    #[must_use]
    pub fn grid(&self) -> &Grid2 {
        &self.grid
    }

    /// Number of stored matrix entries (5-point pattern).
    #[must_use]
    pub fn nonzeros(&self) -> usize {
        self.entries.len()
    }

    /// Solves the steady field for one scene: numeric LU of the potential-flow system (when
    /// the wind is non-zero) and of the transport system, reusing the symbolic analysis.
    ///
    /// # Errors
    /// Config validation errors; [`PlumeError::GridSize`] when `mask` lives on another grid;
    /// [`PlumeError::SourceOutsideDomain`] / [`PlumeError::SourceInObstacle`] for a bad
    /// source; [`PlumeError::InvalidConfig`] when the gas has no way out (no decay, and no
    /// absorbing or outflow boundary reachable from the source); [`PlumeError::Solver`] when
    /// the factorisation fails.
    pub fn solve(
        &self,
        config: &GridPlumeConfig,
        mask: &ObstacleMask,
        source_m: Point3<f64>,
    ) -> Result<GridPlume> {
        config.validate()?;
        check_point("source_m", &source_m)?;
        let grid = self.grid;
        if mask.grid() != &grid || mask.occupied().len() != grid.len() {
            return Err(PlumeError::GridSize {
                what: "obstacle mask (grid differs from the solver's)",
                expected: grid.len(),
                actual: mask.occupied().len(),
            });
        }
        let (si, sj) =
            grid.cell_of(source_m.x, source_m.y)
                .ok_or(PlumeError::SourceOutsideDomain {
                    x_m: source_m.x,
                    y_m: source_m.y,
                })?;
        let source_cell = sj * grid.nx() + si;
        let occupied = mask.occupied();
        if occupied.get(source_cell).copied().unwrap_or(true) {
            return Err(PlumeError::SourceInObstacle {
                x_m: source_m.x,
                y_m: source_m.y,
            });
        }

        let (fx, fy) = if config.wind_mps.norm() > 0.0 {
            self.potential_flow_fluxes(config.wind_mps, occupied)?
        } else {
            (
                vec![0.0; (grid.nx() + 1) * grid.ny()],
                vec![0.0; grid.nx() * (grid.ny() + 1)],
            )
        };

        // Cells reachable from the source through fluid faces; the rest stay at c = 0.
        let reachable = flood_fill(&grid, occupied, &[source_cell]);
        let d = config.diffusivity_m2ps;
        let h = grid.cell_size_m();
        let k_area = config.decay_rate_hz * h * h;
        let mut values = vec![0.0; self.entries.len()];
        let mut rhs = vec![0.0; grid.len()];
        let mut has_sink = k_area > 0.0;
        for (p, slot) in self.slots.iter().enumerate() {
            if !reachable[p] {
                values[slot[0]] = 1.0;
                continue;
            }
            let mut diag = k_area;
            for (f, (nb, flux_out)) in face_iter(&grid, p, &fx, &fy).into_iter().enumerate() {
                match nb {
                    Some(n) if reachable[n] => {
                        diag += d + flux_out.max(0.0);
                        values[slot[f + 1]] = -d + flux_out.min(0.0);
                    }
                    Some(_) => {}
                    None => {
                        let out = match config.boundary {
                            Boundary::Zero => 2.0 * d + flux_out.max(0.0),
                            Boundary::Open => flux_out.max(0.0),
                        };
                        has_sink |= out > 0.0;
                        diag += out;
                    }
                }
            }
            values[slot[0]] = diag;
        }
        if !has_sink {
            return Err(PlumeError::InvalidConfig(
                "no steady state: zero decay and no absorbing or outflow boundary reachable \
                 from the source (use decay_rate_hz > 0, Boundary::Zero or a wind)"
                    .into(),
            ));
        }
        rhs[source_cell] = config.emission_rate;
        let conc = self.factor_and_solve(&values, rhs, "transport")?;
        // Upwind FV is positivity preserving; clamp round-off below zero.
        let conc: Vec<f64> = conc.into_iter().map(|c| c.max(0.0)).collect();
        let usable: Vec<bool> = reachable.clone();
        tracing::debug!(
            cells = grid.len(),
            reachable = reachable.iter().filter(|&&r| r).count(),
            "grid plume solved"
        );
        Ok(GridPlume {
            grid,
            config: *config,
            source_m,
            concentration: conc,
            usable,
            flux_x: fx,
            flux_y: fy,
            time_s: 0.0,
        })
    }

    fn factor_and_solve(&self, values: &[f64], mut rhs: Vec<f64>, what: &str) -> Result<Vec<f64>> {
        let mat = SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .map_err(|e| PlumeError::Solver(format!("{what} matrix: {e:?}")))?;
        let lu = Lu::try_new_with_symbolic(self.symbolic_lu.clone(), mat.as_ref())
            .map_err(|e| PlumeError::Solver(format!("{what} LU: {e:?}")))?;
        lu.solve_in_place(faer::ColMut::from_slice_mut(&mut rhs));
        if let Some((index, &value)) = rhs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PlumeError::Solver(format!(
                "{what} solution[{index}] = {value} (singular system)"
            )));
        }
        Ok(rhs)
    }

    /// Face fluxes (m^2/s, positive along +x / +y) of the discrete potential flow.
    fn potential_flow_fluxes(
        &self,
        wind: Vector2<f64>,
        occupied: &[bool],
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let grid = self.grid;
        let (nx, ny) = (grid.nx(), grid.ny());
        let h = grid.cell_size_m();
        let o = grid.origin_m();
        let phi_at = |x: f64, y: f64| wind.x * x + wind.y * y;
        // Fluid cells connected to the domain edge carry flow; enclosed pockets are still air.
        let mut seeds = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                if i == 0 || j == 0 || i + 1 == nx || j + 1 == ny {
                    seeds.push(j * nx + i);
                }
            }
        }
        let active = flood_fill(&grid, occupied, &seeds);
        let zero_flux = vec![0.0; (nx + 1) * ny];
        let zero_flux_y = vec![0.0; nx * (ny + 1)];
        let mut values = vec![0.0; self.entries.len()];
        let mut rhs = vec![0.0; grid.len()];
        for (p, slot) in self.slots.iter().enumerate() {
            if !active[p] {
                values[slot[0]] = 1.0;
                continue;
            }
            let (i, j) = (p % nx, p / nx);
            let mut diag = 0.0;
            for (f, (nb, _)) in face_iter(&grid, p, &zero_flux, &zero_flux_y)
                .into_iter()
                .enumerate()
            {
                match nb {
                    Some(n) if active[n] => {
                        diag += 1.0;
                        values[slot[f + 1]] = -1.0;
                    }
                    Some(_) => {}
                    None => {
                        let (bx, by) = face_centre(o.x, o.y, h, i, j, f);
                        diag += 2.0;
                        rhs[p] += 2.0 * phi_at(bx, by);
                    }
                }
            }
            values[slot[0]] = diag;
        }
        let phi = self.factor_and_solve(&values, rhs, "potential flow")?;
        let mut fx = vec![0.0; (nx + 1) * ny];
        let mut fy = vec![0.0; nx * (ny + 1)];
        for j in 0..ny {
            for fi in 0..=nx {
                // Face between cell fi-1 (west) and fi (east).
                let w = (fi > 0).then(|| j * nx + fi - 1);
                let e = (fi < nx).then(|| j * nx + fi);
                fx[j * (nx + 1) + fi] = match (w, e) {
                    (Some(a), Some(b)) if active[a] && active[b] => phi[b] - phi[a],
                    (None, Some(b)) if active[b] => {
                        2.0 * (phi[b] - phi_at(o.x, o.y + (j as f64 + 0.5) * h))
                    }
                    (Some(a), None) if active[a] => {
                        2.0 * (phi_at(o.x + nx as f64 * h, o.y + (j as f64 + 0.5) * h) - phi[a])
                    }
                    _ => 0.0,
                };
            }
        }
        for fj in 0..=ny {
            for i in 0..nx {
                let s = (fj > 0).then(|| (fj - 1) * nx + i);
                let n = (fj < ny).then(|| fj * nx + i);
                fy[fj * nx + i] = match (s, n) {
                    (Some(a), Some(b)) if active[a] && active[b] => phi[b] - phi[a],
                    (None, Some(b)) if active[b] => {
                        2.0 * (phi[b] - phi_at(o.x + (i as f64 + 0.5) * h, o.y))
                    }
                    (Some(a), None) if active[a] => {
                        2.0 * (phi_at(o.x + (i as f64 + 0.5) * h, o.y + ny as f64 * h) - phi[a])
                    }
                    _ => 0.0,
                };
            }
        }
        Ok((fx, fy))
    }
}

/// Centre of face `f` (0 W, 1 E, 2 S, 3 N) of cell `(i, j)`.
fn face_centre(x0: f64, y0: f64, h: f64, i: usize, j: usize, f: usize) -> (f64, f64) {
    let cx = x0 + (i as f64 + 0.5) * h;
    let cy = y0 + (j as f64 + 0.5) * h;
    match f {
        0 => (cx - 0.5 * h, cy),
        1 => (cx + 0.5 * h, cy),
        2 => (cx, cy - 0.5 * h),
        _ => (cx, cy + 0.5 * h),
    }
}

/// For cell `p`: `(neighbour, outward flux)` through its W, E, S, N faces; the neighbour is
/// `None` on the domain edge.
fn face_iter(grid: &Grid2, p: usize, fx: &[f64], fy: &[f64]) -> [(Option<usize>, f64); 4] {
    let nx = grid.nx();
    let ny = grid.ny();
    let (i, j) = (p % nx, p / nx);
    let get = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
    [
        ((i > 0).then(|| p - 1), -get(fx, j * (nx + 1) + i)),
        ((i + 1 < nx).then(|| p + 1), get(fx, j * (nx + 1) + i + 1)),
        ((j > 0).then(|| p - nx), -get(fy, j * nx + i)),
        ((j + 1 < ny).then(|| p + nx), get(fy, (j + 1) * nx + i)),
    ]
}

/// Fluid cells 4-connected to any of `seeds` (seeds that are obstacles are skipped).
fn flood_fill(grid: &Grid2, occupied: &[bool], seeds: &[usize]) -> Vec<bool> {
    let n = grid.len();
    let free = |k: usize| !occupied.get(k).copied().unwrap_or(true);
    let mut seen = vec![false; n];
    let mut stack: Vec<usize> = Vec::new();
    for &s in seeds {
        if s < n && free(s) && !seen[s] {
            seen[s] = true;
            stack.push(s);
        }
    }
    let zeros: [f64; 0] = [];
    while let Some(p) = stack.pop() {
        for (nb, _) in face_iter(grid, p, &zeros, &zeros) {
            if let Some(q) = nb
                && free(q)
                && !seen[q]
            {
                seen[q] = true;
                stack.push(q);
            }
        }
    }
    seen
}

/// A solved steady grid field: cell-centred concentrations with masked bilinear queries.
///
/// `z` is ignored (depth-averaged 2D model, the paper's Sec. III assumption). Outside the
/// grid the concentration is 0; inside obstacles and unreachable pockets it is 0.
#[derive(Debug, Clone)]
pub struct GridPlume {
    grid: Grid2,
    config: GridPlumeConfig,
    source_m: Point3<f64>,
    concentration: Vec<f64>,
    usable: Vec<bool>,
    flux_x: Vec<f64>,
    flux_y: Vec<f64>,
    time_s: f64,
}

impl GridPlume {
    /// One-shot solve: builds a [`GridSolver`] for `mask`'s grid and solves. Prefer keeping a
    /// `GridSolver` when solving many scenes on the same grid size.
    ///
    /// # Errors
    /// As [`GridSolver::new`] and [`GridSolver::solve`].
    pub fn solve(
        config: &GridPlumeConfig,
        mask: &ObstacleMask,
        source_m: Point3<f64>,
    ) -> Result<Self> {
        GridSolver::new(*mask.grid())?.solve(config, mask, source_m)
    }

    /// The grid.
    #[must_use]
    pub fn grid(&self) -> &Grid2 {
        &self.grid
    }

    /// The config solved with.
    #[must_use]
    pub fn config(&self) -> &GridPlumeConfig {
        &self.config
    }

    /// Cell-centred concentrations, row-major (`j * nx + i`).
    #[must_use]
    pub fn cell_values(&self) -> &[f64] {
        &self.concentration
    }

    /// Concentration of cell `(i, j)`; `None` outside the grid.
    #[must_use]
    pub fn cell_value(&self, i: usize, j: usize) -> Option<f64> {
        self.grid
            .index(i, j)
            .and_then(|k| self.concentration.get(k).copied())
    }

    /// Net volumetric flux (m^2/s, per unit depth) through the east face of cell `(i, j)`
    /// (positive along +x); `i` may be `nx - 1` (domain edge). Advection only.
    #[must_use]
    pub fn wind_flux_east(&self, i: usize, j: usize) -> Option<f64> {
        let nx = self.grid.nx();
        (i < nx && j < self.grid.ny()).then(|| self.flux_x.get(j * (nx + 1) + i + 1).copied())?
    }

    /// Total gas flux (m^2/s x concentration, per unit depth) from cell `(i, j)` into its
    /// east neighbour, diffusion plus upwind advection, exactly as the solver balances it.
    /// `None` on the last column; zero across an obstacle face.
    #[must_use]
    pub fn gas_flux_east(&self, i: usize, j: usize) -> Option<f64> {
        let a = self.grid.index(i, j)?;
        let b = self.grid.index(i + 1, j)?;
        if !(self.usable.get(a).copied()? && self.usable.get(b).copied()?) {
            return Some(0.0);
        }
        let f = self.wind_flux_east(i, j)?;
        let (ca, cb) = (self.concentration[a], self.concentration[b]);
        Some(self.config.diffusivity_m2ps * (ca - cb) + f.max(0.0) * ca + f.min(0.0) * cb)
    }

    /// Gas budget of the solution (see [`MassBalance`]).
    #[must_use]
    pub fn mass_balance(&self) -> MassBalance {
        let g = self.grid;
        let h = g.cell_size_m();
        let d = self.config.diffusivity_m2ps;
        let mut decay = 0.0;
        let mut out = 0.0;
        for (p, &c) in self.concentration.iter().enumerate() {
            if !self.usable[p] {
                continue;
            }
            decay += self.config.decay_rate_hz * h * h * c;
            for (nb, flux_out) in face_iter(&g, p, &self.flux_x, &self.flux_y) {
                if nb.is_none() {
                    out += match self.config.boundary {
                        Boundary::Zero => 2.0 * d * c + flux_out.max(0.0) * c,
                        Boundary::Open => flux_out.max(0.0) * c,
                    };
                }
            }
        }
        MassBalance {
            source: self.config.emission_rate,
            decay,
            boundary_outflow: out,
        }
    }

    /// The largest cell value (the source cell's, in practice).
    #[must_use]
    pub fn max_cell_value(&self) -> f64 {
        self.concentration.iter().copied().fold(0.0, f64::max)
    }
}

impl ConcentrationField for GridPlume {
    fn concentration(&self, point_m: &Point3<f64>) -> f64 {
        self.grid
            .interpolate(&self.concentration, &self.usable, point_m.x, point_m.y)
    }

    fn advance(&mut self, dt_s: f64) -> Result<()> {
        check_dt(dt_s)?;
        self.time_s += dt_s;
        Ok(())
    }

    fn time_s(&self) -> f64 {
        self.time_s
    }

    fn source_position(&self) -> Point3<f64> {
        self.source_m
    }

    fn peak_concentration(&self) -> Option<f64> {
        Some(self.max_cell_value())
    }

    /// Cell-centred wind of the potential flow (m/s), mean of the cell's face velocities.
    fn wind_at(&self, point_m: &Point3<f64>) -> Option<Vector3<f64>> {
        let (i, j) = self.grid.cell_of(point_m.x, point_m.y)?;
        let nx = self.grid.nx();
        let h = self.grid.cell_size_m();
        let w = self.flux_x.get(j * (nx + 1) + i).copied()?;
        let e = self.flux_x.get(j * (nx + 1) + i + 1).copied()?;
        let s = self.flux_y.get(j * nx + i).copied()?;
        let n = self.flux_y.get((j + 1) * nx + i).copied()?;
        Some(Vector3::new(0.5 * (w + e) / h, 0.5 * (s + n) / h, 0.0))
    }
}
