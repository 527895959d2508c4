//! Exact solution of the Riemann problem for an ideal gas (Toro 2009,
//! *Riemann Solvers and Numerical Methods for Fluid Dynamics*, ch. 4):
//! star pressure by Newton iteration on `f_L(p) + f_R(p) + u_R - u_L = 0`,
//! then self-similar sampling in `x/t`.

/// Primitive state: density, velocity, pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    pub rho: f64,
    pub v: f64,
    pub p: f64,
}

/// The solved problem: star region and wave speeds.
#[derive(Clone, Copy, Debug)]
pub struct RiemannSolution {
    pub gamma: f64,
    pub left: Primitive,
    pub right: Primitive,
    pub p_star: f64,
    pub v_star: f64,
    pub rho_star_left: f64,
    pub rho_star_right: f64,
}

/// The wave a side sends out: a shock where the star pressure is above the
/// side's, a rarefaction where below, none where equal (to 1e-12, as beside
/// a contact at rest).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wave {
    None,
    Shock,
    Rarefaction,
}

/// Positions of the waves at time `t` for a diaphragm at `x0`.
#[derive(Clone, Copy, Debug)]
pub struct WavePositions {
    /// Head and tail of the left rarefaction (equal to the shock for a left shock).
    pub left_head: f64,
    pub left_tail: f64,
    pub contact: f64,
    /// Right shock (or rarefaction head).
    pub right_front: f64,
}

fn sound(gamma: f64, s: &Primitive) -> f64 {
    (gamma * s.p / s.rho).sqrt()
}

/// `f_K(p)` and its derivative (Toro eqs. 4.6-4.7, 4.37).
fn f_k(gamma: f64, p: f64, s: &Primitive) -> (f64, f64) {
    let c = sound(gamma, s);
    if p > s.p {
        let a = 2.0 / ((gamma + 1.0) * s.rho);
        let b = (gamma - 1.0) / (gamma + 1.0) * s.p;
        let q = (a / (p + b)).sqrt();
        ((p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (b + p)))
    } else {
        let e = (gamma - 1.0) / (2.0 * gamma);
        let r = p / s.p;
        (
            2.0 * c / (gamma - 1.0) * (r.powf(e) - 1.0),
            r.powf(-(gamma + 1.0) / (2.0 * gamma)) / (s.rho * c),
        )
    }
}

impl RiemannSolution {
    /// The left state's wave.
    pub fn left_wave(&self) -> Wave {
        self.wave_into(self.left.p)
    }

    /// The right state's wave.
    pub fn right_wave(&self) -> Wave {
        self.wave_into(self.right.p)
    }

    fn wave_into(&self, p: f64) -> Wave {
        if (self.p_star - p).abs() <= 1e-12 * p.abs() {
            Wave::None
        } else if self.p_star > p {
            Wave::Shock
        } else {
            Wave::Rarefaction
        }
    }

    /// Solves the problem; `None` if the states generate vacuum.
    pub fn solve(gamma: f64, left: Primitive, right: Primitive) -> Option<Self> {
        let (cl, cr) = (sound(gamma, &left), sound(gamma, &right));
        if 2.0 / (gamma - 1.0) * (cl + cr) <= right.v - left.v {
            return None;
        }
        // Two-rarefaction guess (Toro eq. 4.46), robust for shock tubes.
        let e = (gamma - 1.0) / (2.0 * gamma);
        let mut p = ((cl + cr - 0.5 * (gamma - 1.0) * (right.v - left.v))
            / (cl / left.p.powf(e) + cr / right.p.powf(e)))
        .powf(1.0 / e)
        .max(1e-12 * (left.p + right.p));
        for _ in 0..100 {
            let (fl, dl) = f_k(gamma, p, &left);
            let (fr, dr) = f_k(gamma, p, &right);
            let next = (p - (fl + fr + right.v - left.v) / (dl + dr)).max(1e-14 * p);
            let change = 2.0 * (next - p).abs() / (next + p);
            p = next;
            if change < 1e-15 {
                break;
            }
        }
        let (fl, _) = f_k(gamma, p, &left);
        let (fr, _) = f_k(gamma, p, &right);
        let v_star = 0.5 * (left.v + right.v) + 0.5 * (fr - fl);
        let g6 = (gamma - 1.0) / (gamma + 1.0);
        let star_rho = |s: &Primitive| {
            let r = p / s.p;
            if p > s.p {
                s.rho * (r + g6) / (g6 * r + 1.0)
            } else {
                s.rho * r.powf(1.0 / gamma)
            }
        };
        Some(Self {
            gamma,
            left,
            right,
            p_star: p,
            v_star,
            rho_star_left: star_rho(&left),
            rho_star_right: star_rho(&right),
        })
    }

    /// State at similarity coordinate `xi = (x - x0) / t`.
    pub fn sample(&self, xi: f64) -> Primitive {
        let g = self.gamma;
        let (l, r) = (self.left, self.right);
        let (cl, cr) = (sound(g, &l), sound(g, &r));
        let ps = self.p_star;
        if xi <= self.v_star {
            if ps > l.p {
                let sl =
                    l.v - cl * ((g + 1.0) / (2.0 * g) * ps / l.p + (g - 1.0) / (2.0 * g)).sqrt();
                if xi <= sl {
                    l
                } else {
                    Primitive {
                        rho: self.rho_star_left,
                        v: self.v_star,
                        p: ps,
                    }
                }
            } else {
                let head = l.v - cl;
                let c_star = cl * (ps / l.p).powf((g - 1.0) / (2.0 * g));
                let tail = self.v_star - c_star;
                if xi <= head {
                    l
                } else if xi > tail {
                    Primitive {
                        rho: self.rho_star_left,
                        v: self.v_star,
                        p: ps,
                    }
                } else {
                    let v = 2.0 / (g + 1.0) * (cl + 0.5 * (g - 1.0) * l.v + xi);
                    let c = 2.0 / (g + 1.0) * (cl + 0.5 * (g - 1.0) * (l.v - xi));
                    Primitive {
                        rho: l.rho * (c / cl).powf(2.0 / (g - 1.0)),
                        v,
                        p: l.p * (c / cl).powf(2.0 * g / (g - 1.0)),
                    }
                }
            }
        } else if ps > r.p {
            let sr = r.v + cr * ((g + 1.0) / (2.0 * g) * ps / r.p + (g - 1.0) / (2.0 * g)).sqrt();
            if xi >= sr {
                r
            } else {
                Primitive {
                    rho: self.rho_star_right,
                    v: self.v_star,
                    p: ps,
                }
            }
        } else {
            let head = r.v + cr;
            let c_star = cr * (ps / r.p).powf((g - 1.0) / (2.0 * g));
            let tail = self.v_star + c_star;
            if xi >= head {
                r
            } else if xi <= tail {
                Primitive {
                    rho: self.rho_star_right,
                    v: self.v_star,
                    p: ps,
                }
            } else {
                let v = 2.0 / (g + 1.0) * (-cr + 0.5 * (g - 1.0) * r.v + xi);
                let c = 2.0 / (g + 1.0) * (cr - 0.5 * (g - 1.0) * (r.v - xi));
                Primitive {
                    rho: r.rho * (c / cr).powf(2.0 / (g - 1.0)),
                    v,
                    p: r.p * (c / cr).powf(2.0 * g / (g - 1.0)),
                }
            }
        }
    }

    /// Wave positions at time `t` for a diaphragm at `x0`.
    pub fn waves(&self, x0: f64, t: f64) -> WavePositions {
        let g = self.gamma;
        let (l, r) = (self.left, self.right);
        let (cl, cr) = (sound(g, &l), sound(g, &r));
        let ps = self.p_star;
        let (lh, lt) = if ps > l.p {
            let s = l.v - cl * ((g + 1.0) / (2.0 * g) * ps / l.p + (g - 1.0) / (2.0 * g)).sqrt();
            (s, s)
        } else {
            (
                l.v - cl,
                self.v_star - cl * (ps / l.p).powf((g - 1.0) / (2.0 * g)),
            )
        };
        let rf = if ps > r.p {
            r.v + cr * ((g + 1.0) / (2.0 * g) * ps / r.p + (g - 1.0) / (2.0 * g)).sqrt()
        } else {
            r.v + cr
        };
        WavePositions {
            left_head: x0 + lh * t,
            left_tail: x0 + lt * t,
            contact: x0 + self.v_star * t,
            right_front: x0 + rf * t,
        }
    }
}
