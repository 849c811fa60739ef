//! Discrete Soft Actor-Critic: the paper's V-critic form and the modern twin-Q form.
//!
//! With `p = pi(.|s)`, `log p` from a log-softmax and `B` the batch size:
//!
//! **Paper** (Haarnoja 2018a, discrete actions, fixed `alpha`):
//! - `J_Q = mean 1/2 (Q(s,a) - r - gamma (1-d) V_targ(s'))^2`
//! - `J_V = mean 1/2 (V(s) - sum_a p_a (Q(s,a) - alpha log p_a))^2`
//! - `J_pi = mean sum_a p_a (alpha log p_a - Q(s,a))`
//! - `V_targ <- tau V + (1-tau) V_targ`
//!
//! **Modern** (Christodoulou 2019):
//! - `y = r + gamma (1-d) sum_a p'_a (min_i Q_i,targ(s',a) - alpha log p'_a)`
//! - `J_Qi = mean 1/2 (Q_i(s,a) - y)^2`, `J_pi = mean sum_a p_a (alpha log p_a - min_i Q_i(s,a))`
//! - `J_alpha = mean sum_a p_a (-alpha (log p_a + H_target))`, optimised in `log alpha`,
//!   `H_target = ratio * ln |A|`
//! - `Q_i,targ <- tau Q_i + (1-tau) Q_i,targ`
//!
//! `d` is the *terminated* flag: truncated episodes are bootstrapped.
//! The actor gradient w.r.t. its logits is `p_j (g_j - sum_a p_a g_a) / B` with
//! `g = alpha log p - Q` (the softmax Jacobian; the constant from
//! `d(p log p)/dp` cancels).

use crate::activation::log_softmax_rows;
use crate::adam::{ScalarAdam, adam_step};
use crate::config::{SacConfig, SacVariant};
use crate::environment::ObservationSpec;
use crate::error::{Result, SacError, check_len, invalid};
use crate::network::Network;
use crate::policy::Policy;
use crate::prof::span;
use crate::replay::Batch;
use rand::Rng;

/// How a policy turns probabilities into an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionSelection {
    /// The most probable action (lowest index on ties).
    Greedy,
    /// A draw from the policy's distribution.
    Sample,
}

/// The action index `mode` picks from `probs`: the most probable (lowest index on ties; NaN
/// entries never win), or a draw with one uniform number (inverse CDF; the last index if the
/// probabilities sum below the draw). Every policy of the workspace acts through this one
/// function, so a greedy or sampled decision means the same everywhere.
pub fn select_action(probs: &[f32], mode: ActionSelection, rng: &mut impl Rng) -> usize {
    match mode {
        ActionSelection::Greedy => {
            let mut best = 0;
            let mut best_p = f32::NEG_INFINITY;
            for (i, &p) in probs.iter().enumerate() {
                if p > best_p {
                    best = i;
                    best_p = p;
                }
            }
            best
        }
        ActionSelection::Sample => {
            let u: f32 = rng.random();
            let mut acc = 0.0;
            for (i, &p) in probs.iter().enumerate() {
                acc += p;
                if u < acc {
                    return i;
                }
            }
            probs.len().saturating_sub(1)
        }
    }
}

/// Losses and diagnostics of one [`SacAgent::update`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct UpdateStats {
    /// Actor loss `J_pi`.
    pub actor_loss: f32,
    /// Q loss (the mean of both for twin Q).
    pub q_loss: f32,
    /// V loss (`Paper` form only).
    pub v_loss: Option<f32>,
    /// Temperature loss (`Modern` with auto alpha only).
    pub alpha_loss: Option<f32>,
    /// Temperature after the update.
    pub alpha: f32,
    /// Mean policy entropy on the batch (nats).
    pub entropy: f32,
    /// Mean `Q(s, a)` of the batch's actions.
    pub mean_q: f32,
}

#[derive(Debug, Clone)]
#[expect(
    clippy::large_enum_variant,
    reason = "one value per agent, never moved in hot code"
)]
pub(crate) enum Critics {
    Paper {
        q: Network,
        v: Network,
        v_target: Network,
    },
    Modern {
        q1: Network,
        q2: Network,
        q1_target: Network,
        q2_target: Network,
    },
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    logits: Vec<f32>,
    logits_next: Vec<f32>,
    logp: Vec<f32>,
    logp_next: Vec<f32>,
    q1: Vec<f32>,
    q2: Vec<f32>,
    q1_next: Vec<f32>,
    q2_next: Vec<f32>,
    v: Vec<f32>,
    v_next: Vec<f32>,
    d_actor: Vec<f32>,
    d_q1: Vec<f32>,
    d_q2: Vec<f32>,
    d_v: Vec<f32>,
    /// Shared encoder: online features of `s`, of `s'`, target features of `s'`.
    feat: Vec<f32>,
    feat_next: Vec<f32>,
    feat_target: Vec<f32>,
    /// Shared encoder: `dL/d features` summed over the critic heads.
    d_feat: Vec<f32>,
}

fn run(net: &mut Network, obs: &[f32], batch: usize, out: &mut Vec<f32>) {
    let y = net.forward_unchecked(obs, batch);
    out.clear();
    out.extend_from_slice(y);
}

fn join2<A: Send, B: Send>(
    par: bool,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    if par { rayon::join(a, b) } else { (a(), b()) }
}

fn fill(v: &mut Vec<f32>, n: usize) {
    v.clear();
    v.resize(n, 0.0);
}

/// A discrete SAC learner: actor, critics, targets, optimiser state and temperature.
#[derive(Debug)]
pub struct SacAgent {
    pub(crate) config: SacConfig,
    spec: ObservationSpec,
    num_actions: usize,
    pub(crate) actor: Network,
    pub(crate) critics: Critics,
    pub(crate) log_alpha: f32,
    pub(crate) alpha_adam: ScalarAdam,
    pub(crate) updates: u64,
    pool: Option<rayon::ThreadPool>,
    scratch: Scratch,
}

impl SacAgent {
    /// Builds all networks (targets start as copies) with weights drawn from `rng`.
    ///
    /// # Errors
    /// Invalid config, a network that does not fit `spec`, or fewer than 2 actions.
    pub fn new(
        config: SacConfig,
        spec: ObservationSpec,
        num_actions: usize,
        rng: &mut impl Rng,
    ) -> Result<Self> {
        config.validate()?;
        if num_actions < 2 {
            return Err(invalid(
                "num_actions",
                "discrete SAC needs at least 2 actions",
            ));
        }
        let net = &config.network;
        let actor = Network::new(net, spec, num_actions, "actor", rng)?;
        let critics = match config.variant {
            SacVariant::Paper => {
                let q = Network::new(net, spec, num_actions, "q", rng)?;
                let v = Network::new(net, spec, 1, "v", rng)?;
                let mut v_target = Network::new(net, spec, 1, "v_target", rng)?;
                v_target.copy_from(&v)?;
                Critics::Paper { q, v, v_target }
            }
            SacVariant::Modern => {
                let q1 = Network::new(net, spec, num_actions, "q1", rng)?;
                let q2 = Network::new(net, spec, num_actions, "q2", rng)?;
                let mut q1_target = Network::new(net, spec, num_actions, "q1_target", rng)?;
                let mut q2_target = Network::new(net, spec, num_actions, "q2_target", rng)?;
                q1_target.copy_from(&q1)?;
                q2_target.copy_from(&q2)?;
                Critics::Modern {
                    q1,
                    q2,
                    q1_target,
                    q2_target,
                }
            }
        };
        let mut actor = actor;
        let mut critics = critics;
        if config.shared_encoder {
            // One encoder: the first critic's; targets start as copies again.
            match &mut critics {
                Critics::Paper { q, v, v_target } => {
                    actor.copy_encoder_from(q);
                    v.copy_encoder_from(q);
                    v_target.copy_from(v)?;
                }
                Critics::Modern {
                    q1,
                    q2,
                    q1_target,
                    q2_target,
                } => {
                    actor.copy_encoder_from(q1);
                    q2.copy_encoder_from(q1);
                    q1_target.copy_from(q1)?;
                    q2_target.copy_from(q2)?;
                }
            }
        }
        let pool = if config.threads > 1 {
            rayon::ThreadPoolBuilder::new()
                .num_threads(config.threads)
                .build()
                .ok()
        } else {
            None
        };
        Ok(Self {
            log_alpha: config.alpha.ln(),
            config,
            spec,
            num_actions,
            actor,
            critics,
            alpha_adam: ScalarAdam::default(),
            updates: 0,
            pool,
            scratch: Scratch::default(),
        })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &SacConfig {
        &self.config
    }

    /// Observation shape.
    #[must_use]
    pub fn spec(&self) -> ObservationSpec {
        self.spec
    }

    /// Number of actions.
    #[must_use]
    pub fn num_actions(&self) -> usize {
        self.num_actions
    }

    /// Current temperature `alpha`.
    #[must_use]
    pub fn alpha(&self) -> f32 {
        self.log_alpha.exp()
    }

    /// Updates performed so far.
    #[must_use]
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// The actor network.
    #[must_use]
    pub fn actor(&self) -> &Network {
        &self.actor
    }

    /// Every network with its role name (`actor`, `q`, `v`, `v_target` or
    /// `actor`, `q1`, `q2`, `q1_target`, `q2_target`), in checkpoint order.
    #[must_use]
    pub fn networks(&self) -> Vec<(&'static str, &Network)> {
        let mut out = vec![("actor", &self.actor)];
        match &self.critics {
            Critics::Paper { q, v, v_target } => {
                out.extend([("q", q), ("v", v), ("v_target", v_target)]);
            }
            Critics::Modern {
                q1,
                q2,
                q1_target,
                q2_target,
            } => out.extend([
                ("q1", q1),
                ("q2", q2),
                ("q1_target", q1_target),
                ("q2_target", q2_target),
            ]),
        }
        out
    }

    pub(crate) fn networks_mut(&mut self) -> Vec<&mut Network> {
        let mut out = vec![&mut self.actor];
        match &mut self.critics {
            Critics::Paper { q, v, v_target } => out.extend([q, v, v_target]),
            Critics::Modern {
                q1,
                q2,
                q1_target,
                q2_target,
            } => out.extend([q1, q2, q1_target, q2_target]),
        }
        out
    }

    /// Policy probabilities for one observation `[history, c, h, w]`.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] for a wrong-sized observation.
    pub fn action_probs(&mut self, obs: &[f32]) -> Result<&[f32]> {
        check_len("observation", self.spec.observation_len(), obs.len())?;
        let a = self.num_actions;
        let logits = self.actor.forward_unchecked(obs, 1);
        let s = &mut self.scratch.logp;
        fill(s, a);
        log_softmax_rows(logits, a, s);
        for v in s.iter_mut() {
            *v = v.exp();
        }
        Ok(&self.scratch.logp[..a])
    }

    /// Chooses an action for one observation.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] for a wrong-sized observation.
    pub fn act(&mut self, obs: &[f32], mode: ActionSelection, rng: &mut impl Rng) -> Result<usize> {
        let probs = self.action_probs(obs)?;
        Ok(select_action(probs, mode, rng))
    }

    /// A standalone policy (copy of the actor) with frame-feature caching for online use.
    #[must_use]
    pub fn policy(&self) -> Policy {
        Policy::new(self.actor.clone())
    }

    /// One gradient step on every network from `batch`.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] for a batch of another shape;
    /// [`SacError::NonFinite`] if a loss is NaN/inf (no parameter is changed then).
    pub fn update(&mut self, batch: &Batch) -> Result<UpdateStats> {
        let b = batch.len();
        if b == 0 {
            return Err(SacError::NotEnoughData {
                available: 0,
                required: 1,
            });
        }
        let olen = self.spec.observation_len();
        check_len("batch observations", b * olen, batch.obs.len())?;
        check_len("batch next observations", b * olen, batch.next_obs.len())?;
        if let Some(&a) = batch.actions.iter().find(|&&a| a >= self.num_actions) {
            return Err(SacError::InvalidAction {
                action: a,
                num_actions: self.num_actions,
            });
        }
        let pool = self.pool.take();
        let out = match &pool {
            Some(p) => p.install(|| self.update_inner(batch, true)),
            None => self.update_inner(batch, false),
        };
        self.pool = pool;
        out
    }

    fn update_inner(&mut self, batch: &Batch, par: bool) -> Result<UpdateStats> {
        match self.config.variant {
            SacVariant::Paper => self.update_paper(batch, par),
            SacVariant::Modern => self.update_modern(batch, par),
        }
    }

    fn actor_grad(&mut self, b: usize, q_min: impl Fn(usize) -> f32) -> (f32, f32) {
        let a = self.num_actions;
        let alpha = self.alpha();
        let sc = &mut self.scratch;
        fill(&mut sc.logp, b * a);
        log_softmax_rows(&sc.logits, a, &mut sc.logp);
        fill(&mut sc.d_actor, b * a);
        let (mut loss, mut entropy) = (0.0f64, 0.0f64);
        let inv_b = 1.0 / b as f32;
        for i in 0..b {
            let lp = &sc.logp[i * a..(i + 1) * a];
            let d = &mut sc.d_actor[i * a..(i + 1) * a];
            let mut mean_g = 0.0f32;
            for j in 0..a {
                let p = lp[j].exp();
                let g = alpha * lp[j] - q_min(i * a + j);
                d[j] = g;
                mean_g += p * g;
                entropy -= f64::from(p * lp[j]);
            }
            loss += f64::from(mean_g);
            for j in 0..a {
                d[j] = lp[j].exp() * (d[j] - mean_g) * inv_b;
            }
        }
        ((loss / b as f64) as f32, (entropy / b as f64) as f32)
    }

    /// Shared-encoder forwards of the paper form: the encoder (in `q`) on
    /// `s`, the target encoder (in `v_target`) on `s'`, every head on those.
    fn forward_paper_shared(&mut self, batch: &Batch) -> Result<()> {
        let b = batch.len();
        let Critics::Paper { q, v, v_target } = &mut self.critics else {
            return Err(invalid("variant", "critics do not match the variant"));
        };
        let sc = &mut self.scratch;
        copy_into(&mut sc.feat, q.encode_unchecked(&batch.obs, b));
        copy_into(
            &mut sc.feat_target,
            v_target.encode_unchecked(&batch.next_obs, b),
        );
        copy_into(&mut sc.q1, q.head_forward(&sc.feat, b));
        copy_into(&mut sc.v, v.head_forward(&sc.feat, b));
        copy_into(&mut sc.logits, self.actor.head_forward(&sc.feat, b));
        copy_into(&mut sc.v_next, v_target.head_forward(&sc.feat_target, b));
        Ok(())
    }

    /// Shared-encoder forwards of the modern form: the encoder (in `q1`) on
    /// `s` and `s'` (frames shared), the target encoder (in `q1_target`) on
    /// `s'`, every head on those.
    fn forward_modern_shared(&mut self, batch: &Batch) -> Result<()> {
        let b = batch.len();
        let Critics::Modern {
            q1,
            q2,
            q1_target,
            q2_target,
        } = &mut self.critics
        else {
            return Err(invalid("variant", "critics do not match the variant"));
        };
        let sc = &mut self.scratch;
        q1.encode_pair_unchecked(&batch.obs, &batch.next_obs, b, &mut sc.feat_next);
        copy_into(&mut sc.feat, &q1.hidden[..sc.feat_next.len()]);
        copy_into(
            &mut sc.feat_target,
            q1_target.encode_unchecked(&batch.next_obs, b),
        );
        copy_into(&mut sc.q1, q1.head_forward(&sc.feat, b));
        copy_into(&mut sc.q2, q2.head_forward(&sc.feat, b));
        let actor = &mut self.actor;
        copy_into(&mut sc.logits_next, actor.head_forward(&sc.feat_next, b));
        copy_into(&mut sc.logits, actor.head_forward(&sc.feat, b));
        copy_into(&mut sc.q1_next, q1_target.head_forward(&sc.feat_target, b));
        copy_into(&mut sc.q2_next, q2_target.head_forward(&sc.feat_target, b));
        Ok(())
    }

    fn update_paper(&mut self, batch: &Batch, par: bool) -> Result<UpdateStats> {
        let (b, a) = (batch.len(), self.num_actions);
        let (gamma, alpha) = (self.config.gamma, self.alpha());
        if self.config.shared_encoder {
            self.forward_paper_shared(batch)?;
        } else {
            {
                let Critics::Paper { q, v, v_target } = &mut self.critics else {
                    return Err(invalid("variant", "critics do not match the variant"));
                };
                let actor = &mut self.actor;
                let sc = &mut self.scratch;
                let (obs, next) = (&batch.obs[..], &batch.next_obs[..]);
                let (logits, q1, vs, vn) = (&mut sc.logits, &mut sc.q1, &mut sc.v, &mut sc.v_next);
                join2(
                    par,
                    || {
                        run(actor, obs, b, logits);
                        run(v_target, next, b, vn);
                    },
                    || {
                        run(q, obs, b, q1);
                        run(v, obs, b, vs);
                    },
                );
            }
        }
        let q_vals = std::mem::take(&mut self.scratch.q1);
        let (actor_loss, entropy) = self.actor_grad(b, |k| q_vals[k]);
        let sc = &mut self.scratch;
        fill(&mut sc.d_q1, b * a);
        fill(&mut sc.d_v, b);
        let inv_b = 1.0 / b as f32;
        let (mut q_loss, mut v_loss, mut mean_q) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..b {
            let act = batch.actions[i];
            let not_done = if batch.terminated[i] { 0.0 } else { 1.0 };
            let y = batch.rewards[i] + gamma * not_done * sc.v_next[i];
            let qa = q_vals[i * a + act];
            let e = qa - y;
            q_loss += 0.5 * f64::from(e * e);
            mean_q += f64::from(qa);
            sc.d_q1[i * a + act] = e * inv_b;
            let lp = &sc.logp[i * a..(i + 1) * a];
            let soft: f32 = (0..a)
                .map(|j| lp[j].exp() * (q_vals[i * a + j] - alpha * lp[j]))
                .sum();
            let ev = sc.v[i] - soft;
            v_loss += 0.5 * f64::from(ev * ev);
            sc.d_v[i] = ev * inv_b;
        }
        self.scratch.q1 = q_vals;
        let q_loss = (q_loss / b as f64) as f32;
        let v_loss = (v_loss / b as f64) as f32;
        for (what, x) in [
            ("actor loss", actor_loss),
            ("q loss", q_loss),
            ("v loss", v_loss),
        ] {
            if !x.is_finite() {
                return Err(SacError::NonFinite(what));
            }
        }
        self.updates += 1;
        let step = self.updates;
        let cfg = self.config.clone();
        let Critics::Paper { q, v, v_target } = &mut self.critics else {
            return Err(invalid("variant", "critics do not match the variant"));
        };
        let Scratch {
            feat,
            d_actor,
            d_feat,
            d_q1,
            d_v,
            ..
        } = &mut self.scratch;
        step_networks(
            &mut self.actor,
            (q, d_q1, cfg.lr_q),
            (v, d_v, cfg.lr_v),
            (feat, d_actor, d_feat, b),
            &cfg,
            step,
            par,
        );
        span("polyak target update", || {
            v_target.soft_update_from(v, cfg.tau)
        })?;
        Ok(UpdateStats {
            actor_loss,
            q_loss,
            v_loss: Some(v_loss),
            alpha_loss: None,
            alpha,
            entropy,
            mean_q: (mean_q / b as f64) as f32,
        })
    }

    fn update_modern(&mut self, batch: &Batch, par: bool) -> Result<UpdateStats> {
        let (b, a) = (batch.len(), self.num_actions);
        let (gamma, alpha) = (self.config.gamma, self.alpha());
        if self.config.shared_encoder {
            self.forward_modern_shared(batch)?;
        } else {
            {
                let Critics::Modern {
                    q1,
                    q2,
                    q1_target,
                    q2_target,
                } = &mut self.critics
                else {
                    return Err(invalid("variant", "critics do not match the variant"));
                };
                let actor = &mut self.actor;
                let sc = &mut self.scratch;
                let (obs, next) = (&batch.obs[..], &batch.next_obs[..]);
                let Scratch {
                    logits,
                    logits_next,
                    q1: q1s,
                    q2: q2s,
                    q1_next,
                    q2_next,
                    ..
                } = sc;
                join2(
                    par,
                    || {
                        let y = actor.forward_pair_unchecked(obs, next, b, logits_next);
                        logits.clear();
                        logits.extend_from_slice(y);
                        run(q1_target, next, b, q1_next);
                    },
                    || {
                        run(q2_target, next, b, q2_next);
                        run(q1, obs, b, q1s);
                        run(q2, obs, b, q2s);
                    },
                );
            }
        }
        let q1v = std::mem::take(&mut self.scratch.q1);
        let q2v = std::mem::take(&mut self.scratch.q2);
        let (actor_loss, entropy) = self.actor_grad(b, |k| q1v[k].min(q2v[k]));
        let sc = &mut self.scratch;
        fill(&mut sc.logp_next, b * a);
        log_softmax_rows(&sc.logits_next, a, &mut sc.logp_next);
        fill(&mut sc.d_q1, b * a);
        fill(&mut sc.d_q2, b * a);
        let inv_b = 1.0 / b as f32;
        let (mut q_loss, mut mean_q, mut logp_term) = (0.0f64, 0.0f64, 0.0f64);
        let target_entropy = self.config.target_entropy_ratio * (a as f32).ln();
        for i in 0..b {
            let act = batch.actions[i];
            let lpn = &sc.logp_next[i * a..(i + 1) * a];
            let soft_next: f32 = (0..a)
                .map(|j| {
                    let k = i * a + j;
                    lpn[j].exp() * (sc.q1_next[k].min(sc.q2_next[k]) - alpha * lpn[j])
                })
                .sum();
            let not_done = if batch.terminated[i] { 0.0 } else { 1.0 };
            let y = batch.rewards[i] + gamma * not_done * soft_next;
            let k = i * a + act;
            let (e1, e2) = (q1v[k] - y, q2v[k] - y);
            q_loss += 0.25 * f64::from(e1 * e1 + e2 * e2);
            mean_q += f64::from(0.5 * (q1v[k] + q2v[k]));
            sc.d_q1[k] = e1 * inv_b;
            sc.d_q2[k] = e2 * inv_b;
            let lp = &sc.logp[i * a..(i + 1) * a];
            logp_term += f64::from(
                (0..a)
                    .map(|j| lp[j].exp() * (lp[j] + target_entropy))
                    .sum::<f32>(),
            );
        }
        self.scratch.q1 = q1v;
        self.scratch.q2 = q2v;
        let q_loss = (q_loss / b as f64) as f32;
        let logp_term = (logp_term / b as f64) as f32;
        // J_alpha = -alpha * E[sum p (log p + H)], d/d(log alpha) = the same.
        let alpha_loss = -alpha * logp_term;
        for (what, x) in [
            ("actor loss", actor_loss),
            ("q loss", q_loss),
            ("alpha loss", alpha_loss),
        ] {
            if !x.is_finite() {
                return Err(SacError::NonFinite(what));
            }
        }
        self.updates += 1;
        let step = self.updates;
        let cfg = self.config.clone();
        let Critics::Modern {
            q1,
            q2,
            q1_target,
            q2_target,
        } = &mut self.critics
        else {
            return Err(invalid("variant", "critics do not match the variant"));
        };
        let Scratch {
            feat,
            d_actor,
            d_feat,
            d_q1,
            d_q2,
            ..
        } = &mut self.scratch;
        step_networks(
            &mut self.actor,
            (q1, d_q1, cfg.lr_q),
            (q2, d_q2, cfg.lr_q),
            (feat, d_actor, d_feat, b),
            &cfg,
            step,
            par,
        );
        span("polyak target update", || {
            q1_target.soft_update_from(q1, cfg.tau)
        })?;
        span("polyak target update", || {
            q2_target.soft_update_from(q2, cfg.tau)
        })?;
        let alpha_loss = if cfg.auto_alpha {
            self.alpha_adam.step(
                &mut self.log_alpha,
                alpha_loss,
                cfg.lr_alpha,
                &cfg.adam,
                step,
            );
            Some(alpha_loss)
        } else {
            None
        };
        Ok(UpdateStats {
            actor_loss,
            q_loss,
            v_loss: None,
            alpha_loss,
            alpha: self.alpha(),
            entropy,
            mean_q: (mean_q / b as f64) as f32,
        })
    }
}

fn copy_into(dst: &mut Vec<f32>, src: &[f32]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// Adam on the tensors `params[from..]` of `net`.
fn adam_from(net: &mut Network, from: usize, lr: f32, cfg: &SacConfig, step: u64) {
    let params = &mut net.params[from..];
    span("adam", || {
        adam_step(params, lr, &cfg.adam, step, cfg.max_grad_norm)
    });
}

/// One optimiser step of the actor and both critics from their output gradients: three
/// separate backward passes (two levels of `join2`), or through the shared encoder.
fn step_networks(
    actor: &mut Network,
    (first, d_first, lr_first): (&mut Network, &[f32], f32),
    (second, d_second, lr_second): (&mut Network, &[f32], f32),
    (feat, d_actor, d_feat, b): (&[f32], &[f32], &mut Vec<f32>, usize),
    cfg: &SacConfig,
    step: u64,
    par: bool,
) {
    if cfg.shared_encoder {
        shared_step(
            actor,
            (first, d_first, lr_first),
            (second, d_second, lr_second),
            (feat, d_actor, d_feat, b),
            cfg,
            step,
        );
    } else {
        join2(
            par,
            || backward_and_step(actor, d_actor, cfg.lr_actor, cfg, step),
            || {
                join2(
                    par,
                    || backward_and_step(first, d_first, lr_first, cfg, step),
                    || backward_and_step(second, d_second, lr_second, cfg, step),
                )
            },
        );
    }
}

/// The backward half of a shared-encoder update: the actor head on the
/// detached features (its Adam step covers the head only), both critic heads,
/// the encoder (in `main`) from the sum of their feature gradients, Adam on
/// `main` (encoder + head) and on the other critic's head, then the encoder's
/// values copied into the actor and the other critic.
fn shared_step(
    actor: &mut Network,
    (main, d_main, lr_main): (&mut Network, &[f32], f32),
    (other, d_other, lr_other): (&mut Network, &[f32], f32),
    (feat, d_actor, d_feat, b): (&[f32], &[f32], &mut Vec<f32>, usize),
    cfg: &SacConfig,
    step: u64,
) {
    actor.head_backward(feat, d_actor, b);
    let start = actor.head_start();
    adam_from(actor, start, cfg.lr_actor, cfg, step);
    copy_into(d_feat, main.head_backward(feat, d_main, b));
    for (d, o) in d_feat.iter_mut().zip(other.head_backward(feat, d_other, b)) {
        *d += o;
    }
    main.encoder_backward(d_feat);
    adam_from(main, 0, lr_main, cfg, step);
    let start = other.head_start();
    adam_from(other, start, lr_other, cfg, step);
    span("shared encoder copy", || {
        actor.copy_encoder_from(main);
        other.copy_encoder_from(main);
    });
}

/// Backpropagates `d_out` through `net` and applies one Adam step at `lr`
/// (the per-network half of every SAC update, both variants).
fn backward_and_step(net: &mut Network, d_out: &[f32], lr: f32, cfg: &SacConfig, step: u64) {
    net.backward_unchecked(d_out);
    span("adam", || {
        adam_step(&mut net.params, lr, &cfg.adam, step, cfg.max_grad_norm)
    });
}

#[cfg(test)]
mod perf;

#[cfg(test)]
mod shared_tests;
