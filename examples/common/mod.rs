//! Shared helpers of the examples: method names -> policies, and task state -> recording types.

#![allow(dead_code, reason = "each example uses a subset of the helpers")]

use anyhow::{Context, Result, bail};
use gasnav::expert::ExpertConfig;
use gasnav::record::{self, ConcentrationGrid, Event, EventKind, GasReadings, StepRecord};
use gasnav::sac::{ActionSelection, Environment, NetworkConfig, load_actor};
use gasnav::sim::{Action, ObstacleShape, World};
use gasnav::task::{
    EnsembleVote, EpisodeOutcome, FootprintGuard, GasSearchEnv, GreedyPolicy, GuidanceMode,
    ImageConfig, Policy, RandomPolicy, SacPolicy, Shielded, TaskConfig, TaskGuidanceConfig,
    TraditionPolicy,
};
use nalgebra::{Point2, Point3, Vector3};
use std::path::{Path, PathBuf};

/// `println!` for the examples' reports, minus its panic: a reader that has gone away
/// (`evaluate ... | head`) only ends the report, never the run, so the files a run writes after
/// printing are still written. Other write errors are logged.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::common::say_line(format_args!($($arg)*))
    };
}
pub(crate) use say;

/// Writes one line to standard output; see [`say!`].
pub(crate) fn say_line(line: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    if let Err(e) = writeln!(std::io::stdout().lock(), "{line}")
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        tracing::warn!("writing to standard output: {e}");
    }
}

/// Where the shipped trained policy lives (issue 9, `policies/default/`): `actor.safetensors` (a gasnav-sac actor
/// checkpoint), `network.json` (its `NetworkConfig`) and optionally `task.toml` (the task it was
/// trained on, for the image shape).
pub(crate) fn shipped_policy_dir() -> PathBuf {
    policies_dir("default")
}

/// `policies/<name>/` of the workspace.
fn policies_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("policies")
        .join(name)
}

/// `dir` if it holds a loadable policy: an actor (`actor.safetensors` and `network.json`) or an
/// ensemble ([`ENSEMBLE_FILE`]).
fn policy_if_present(dir: PathBuf) -> Option<PathBuf> {
    is_policy_dir(&dir).then_some(dir)
}

/// Whether `dir` holds a loadable policy: one actor, or an ensemble ([`ENSEMBLE_FILE`]).
pub(crate) fn is_policy_dir(dir: &Path) -> bool {
    is_actor_dir(dir) || dir.join(ENSEMBLE_FILE).is_file()
}

/// Whether `dir` holds one actor (`actor.safetensors` and `network.json`).
fn is_actor_dir(dir: &Path) -> bool {
    dir.join("actor.safetensors").is_file() && dir.join("network.json").is_file()
}

/// The file that makes a policy directory an ensemble of actors (`SacPolicy::ensemble`):
/// `members = ["../pooled-3m", ...]`, actor directories relative to the ensemble's own,
/// optionally `vote = "mean"` or `"product"` (how the members' votes combine, `EnsembleVote`;
/// default mean) and optionally an `[expert]` table, the expert behind K when the ensemble runs
/// ([`deployment_expert`]).
pub(crate) const ENSEMBLE_FILE: &str = "ensemble.toml";

/// What [`ENSEMBLE_FILE`] holds.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct EnsembleFile {
    /// The members' actor directories, relative to the ensemble's directory, in voting order.
    members: Vec<PathBuf>,
    /// How the members' votes combine (default: their mean).
    #[serde(default)]
    vote: Option<EnsembleVote>,
    /// The expert behind K when the ensemble runs, instead of the one its members were trained
    /// with (their `task.toml`'s `[guidance.expert]`).
    #[serde(default)]
    expert: Option<ExpertConfig>,
}

/// The parsed [`ENSEMBLE_FILE`] of `dir`, if it has one.
fn ensemble_file(dir: &Path) -> Result<Option<EnsembleFile>> {
    let file = dir.join(ENSEMBLE_FILE);
    if !file.is_file() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?;
    let parsed: EnsembleFile =
        toml::from_str(&text).with_context(|| format!("parsing {}", file.display()))?;
    if let Some(expert) = &parsed.expert {
        expert
            .validate()
            .with_context(|| format!("the [expert] of {}", file.display()))?;
    }
    Ok(Some(parsed))
}

/// The expert the policy directory `dir` runs behind K when it is not the one its actors were
/// trained with: its [`ENSEMBLE_FILE`]'s `[expert]` (e.g. `policies/pooled-3m-utd2-peak-ensemble`:
/// the session-18 actors with the goal stopped at the fitted peak, docs/training.md "Session
/// 21").
pub(crate) fn deployment_expert(dir: &Path) -> Result<Option<ExpertConfig>> {
    Ok(ensemble_file(dir)?.and_then(|f| f.expert))
}

/// How the actors of the policy directory `dir` combine their votes: `given` (the command
/// line's), else its [`ENSEMBLE_FILE`]'s `vote`, else their mean.
pub(crate) fn ensemble_vote(dir: &Path, given: Option<EnsembleVote>) -> Result<EnsembleVote> {
    Ok(match given {
        Some(vote) => vote,
        None => ensemble_file(dir)?.and_then(|f| f.vote).unwrap_or_default(),
    })
}

/// The actor directories the policy directory `dir` stands for: the members its
/// [`ENSEMBLE_FILE`] names, in order, or `dir` itself when it has none. Every member must be an
/// actor directory (no nested ensembles).
pub(crate) fn policy_members(dir: &Path) -> Result<Vec<PathBuf>> {
    let Some(parsed) = ensemble_file(dir)? else {
        return Ok(vec![dir.to_path_buf()]);
    };
    let file = dir.join(ENSEMBLE_FILE);
    anyhow::ensure!(
        !parsed.members.is_empty(),
        "{} names no members",
        file.display()
    );
    let members: Vec<PathBuf> = parsed.members.iter().map(|m| dir.join(m)).collect();
    for member in &members {
        anyhow::ensure!(
            is_actor_dir(member),
            "{}: member {} holds no actor (actor.safetensors and network.json)",
            file.display(),
            member.display()
        );
    }
    Ok(members)
}

/// Where the shipped Raw Data policy lives (`policies/raw/`; evaluated with raw concentrations).
pub(crate) fn shipped_raw_policy() -> Option<PathBuf> {
    policy_if_present(policies_dir("raw"))
}

/// A shipped policy, if one exists.
pub(crate) fn shipped_policy() -> Option<PathBuf> {
    policy_if_present(shipped_policy_dir())
}

/// The file an output directory's command line is written to ([`write_command_line`]).
pub(crate) const COMMAND_FILE: &str = "command.txt";

/// Writes the command line this process was started with, quoted for a POSIX shell, to
/// `dir`/[`COMMAND_FILE`], so that an output directory says how it was made. An argument that
/// is not valid UTF-8 is written lossily (U+FFFD for each bad sequence).
pub(crate) fn write_command_line(dir: &Path) -> Result<()> {
    let args: Vec<String> = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let line = shlex::try_join(args.iter().map(String::as_str))
        .context("quoting the command line (an argument holds a NUL byte)")?;
    let path = dir.join(COMMAND_FILE);
    std::fs::write(&path, line + "\n").with_context(|| format!("writing {}", path.display()))
}

/// `path` relative to the workspace root when it lies inside it (for messages).
pub(crate) fn display_relative(path: &Path) -> String {
    path.strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path)
        .display()
        .to_string()
}

/// The shipped policies `search` prefers, best first (then [`shipped_policy`]):
/// - `pooled-3m-peak-eighteen-ensemble`: the next one's fifteen actors and three runs of the
///   P = 1 recipe trained with a fifth of the boxes under the LiDAR, chosen by the rule fixed
///   before it ran (docs/training.md, "Session 31");
/// - `pooled-3m-peak-fifteen-ensemble`: the next one's twelve actors and three runs of the same
///   recipe with a larger charge, chosen by the rule fixed before it ran (docs/training.md,
///   "Session 25");
/// - `pooled-3m-peak-twelve-ensemble`: the next one's nine actors and three runs of the
///   session-21 recipe trained with a charge for each action the shield would replace (no
///   veto), chosen by the rule fixed before they ran (docs/training.md, "Session 24");
/// - `pooled-3m-peak-nine-ensemble`: the next one's six actors and three more runs of the
///   session-21 recipe, voting together behind the peak-goal expert, chosen by the rule fixed
///   before they ran (docs/training.md, "Session 23");
/// - `pooled-3m-peak-six-ensemble`: the actors of the next two voting together behind the
///   peak-goal expert, chosen by the rule fixed before it ran (docs/training.md, "Session 22");
/// - `pooled-3m-peak-ensemble`: three runs of the session-18 recipe with phase 2 behind the
///   peak-goal expert, which they also run with, chosen by the rule fixed before they ran
///   (docs/training.md, "Session 21");
/// - `pooled-3m-utd2-peak-ensemble`: the actors of `pooled-3m-utd2-ensemble` with the
///   pooled-gradient expert's goal stopped at the fitted peak near the source, chosen by the
///   rule fixed before it ran (session 21);
/// - `pooled-3m-utd2-ensemble`: three runs of the recipe below with twice the updates per step
///   (session 18);
/// - `pooled-3m-paper-schedule-ensemble`: an ensemble of three runs of one recipe on the
///   paper's 1,500 + 500 episodes (the pooled-gradient expert behind K, a 3 m range image, Stop
///   charged, one encoder shared by the critics and read by the actor, each run's weights
///   averaged), chosen by the rule fixed before it ran (docs/training.md, "Session 17");
/// - `pooled-3m-shared-ensemble`: the recipe on 600 + 500 episodes;
/// - `pooled-3m-wait-ensemble8`: eight runs of the recipe with separate encoders;
/// - `pooled-3m-wait-ensemble4` and `pooled-3m-wait-ensemble`: its first four and three;
/// - `pooled-3m-wait-avg` (its first member), `pooled-3m`, `pooled`.
const SHIPPED_PREFERENCE: [&str; 16] = [
    "pooled-3m-peak-eighteen-ensemble",
    "pooled-3m-peak-fifteen-ensemble",
    "pooled-3m-peak-twelve-ensemble",
    "pooled-3m-peak-nine-ensemble",
    "pooled-3m-peak-six-ensemble",
    "pooled-3m-peak-ensemble",
    "pooled-3m-utd2-peak-ensemble",
    "pooled-3m-utd2-ensemble",
    "pooled-3m-paper-schedule-ensemble",
    "pooled-3m-shared-ensemble",
    "pooled-3m-wait-ensemble8",
    "pooled-3m-wait-ensemble4",
    "pooled-3m-wait-ensemble",
    "pooled-3m-wait-avg",
    "pooled-3m",
    "pooled",
];

/// `search --method auto`'s order of preference as help text, read from [`SHIPPED_PREFERENCE`]
/// so that `--help` names what `auto` runs: `` `policies/<first>/`, else ..., else
/// `policies/default/` `` (the fallback of [`best_shipped_policy`]).
pub(crate) fn shipped_preference_text() -> String {
    SHIPPED_PREFERENCE
        .iter()
        .copied()
        .chain(std::iter::once("default"))
        .map(|name| format!("`policies/{name}/`"))
        .collect::<Vec<_>>()
        .join(", else ")
}

/// The best shipped policy for `search`: the first of [`SHIPPED_PREFERENCE`] under
/// `policies/` that holds a policy, else [`shipped_policy`].
pub(crate) fn best_shipped_policy() -> Option<PathBuf> {
    SHIPPED_PREFERENCE
        .iter()
        .find_map(|name| policy_if_present(policies_dir(name)))
        .or_else(shipped_policy)
}

/// The task a `method` runs in, from the preset's `config`: the Raw Data policy (`raw`) reads
/// raw concentrations instead of the guidance image K, and a learned policy (`sac`, `raw`, with
/// or without the shield) sees the inputs it was trained on ([`with_policy_inputs`]).
pub(crate) fn method_config(
    method: &str,
    config: TaskConfig,
    checkpoint_dir: Option<&Path>,
) -> Result<TaskConfig> {
    match base_method(method) {
        "raw" => with_policy_inputs(config.with_mode(GuidanceMode::RawData), checkpoint_dir),
        "sac" => with_policy_inputs(config, checkpoint_dir),
        _ => Ok(config),
    }
}

/// `config` with the inputs of the policy in `dir`, when `dir` has a `task.toml`: its
/// observation images (`[image]`: shape and normalisation) and, when both the policy's task and
/// `config` take their goals from the expert, its frame layout (`guidance.mode`: K alone, or K
/// and the raw-concentration image) and the expert behind K (`guidance.expert` and its
/// schedule; an ensemble's [`deployment_expert`] replaces the members' own, with its own
/// schedule). A policy must see the images it was trained to read, whatever the scene; callers
/// that override the expert do so afterwards. Path guidance and E's view of low obstacles
/// (`image.low_obstacle_height_m`) stay `config`'s: they are chosen where the policy runs.
///
/// For an ensemble the inputs are its first member's, and every member must have been trained
/// on the same ones (the same `task.toml` images and guidance, or none; with the ensemble's own
/// `[expert]`, the members' experts may differ).
pub(crate) fn with_policy_inputs(mut config: TaskConfig, dir: Option<&Path>) -> Result<TaskConfig> {
    let Some(dir) = dir else {
        return Ok(config);
    };
    let members = policy_members(dir)?;
    let deployed = deployment_expert(dir)?;
    let inputs = members
        .iter()
        .map(|m| trained_inputs(m))
        .collect::<Result<Vec<_>>>()?;
    // An ensemble that names its own expert replaces its members' experts (and their
    // schedules), so only the rest of what they read must agree. Path guidance is chosen where
    // the policy runs (`--path-guidance-m`), whatever its members were trained with, and so is
    // E's view of low obstacles (`--low-obstacle-height-m`).
    let read = |x: &Option<(ImageConfig, TaskGuidanceConfig)>| {
        x.clone().map(|(mut image, mut guidance)| {
            image.low_obstacle_height_m = 0.0;
            guidance.path_inflation_m = 0.0;
            if let Some(expert) = &deployed {
                guidance.expert = *expert;
                guidance.max_steps_per_goal = None;
            }
            (image, guidance)
        })
    };
    let first = read(&inputs[0]);
    if let Some((i, _)) = inputs.iter().enumerate().find(|(_, x)| read(x) != first) {
        bail!(
            "ensemble {}: member {} was trained on other inputs than {} (task.toml `[image]` or \
             `[guidance]`); only actors that read the same frame can vote together",
            dir.display(),
            members[i].display(),
            members[0].display()
        );
    }
    if let Some(Some((image, guidance))) = inputs.into_iter().next() {
        config.image = ImageConfig {
            low_obstacle_height_m: config.image.low_obstacle_height_m,
            ..image
        };
        if guidance.mode.uses_expert() && config.guidance.mode.uses_expert() {
            config.guidance.mode = guidance.mode;
            config.guidance.expert = guidance.expert;
            config.guidance.max_steps_per_goal = guidance.max_steps_per_goal;
        }
    }
    if let Some(expert) = deployed
        && config.guidance.mode.uses_expert()
    {
        config.guidance.expert = expert;
        config.guidance.max_steps_per_goal = None;
    }
    Ok(config)
}

/// The observation images and guidance of the task the actor in `dir` was trained on (its
/// `task.toml`), if it has one.
fn trained_inputs(dir: &Path) -> Result<Option<(ImageConfig, TaskGuidanceConfig)>> {
    let path = dir.join("task.toml");
    if !path.is_file() {
        return Ok(None);
    }
    let trained = TaskConfig::from_toml_file(&path)?;
    Ok(Some((trained.image, trained.guidance)))
}

/// The actors a training run kept under `run/evaluated/<episode>/` (`train
/// --keep-evaluated-actors`), by episode, from `from` on; an `<episode>/` directory may also
/// hold an ensemble ([`ENSEMBLE_FILE`]), for ranking ensembles with `select`.
pub(crate) fn evaluated_actors(run: &Path, from: u64) -> Result<Vec<(u64, PathBuf)>> {
    let dir = run.join("evaluated");
    let entries = std::fs::read_dir(&dir).with_context(|| {
        format!(
            "reading {} (train with --keep-evaluated-actors)",
            dir.display()
        )
    })?;
    let mut found = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("reading {}", dir.display()))?
            .path();
        let episode = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.parse::<u64>().ok());
        match episode {
            Some(e) if e >= from && is_policy_dir(&path) => {
                found.push((e, path));
            }
            Some(_) => {}
            None => tracing::warn!("skipping {}: not an episode directory", path.display()),
        }
    }
    found.sort_unstable_by_key(|c| c.0);
    anyhow::ensure!(
        !found.is_empty(),
        "no evaluated actors from episode {from} on in {}",
        dir.display()
    );
    Ok(found)
}

/// The safety shield's settings on the command line (`gasnav_task::ShieldConfig`; unset flags
/// keep the task's).
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct ShieldArgs {
    /// How far ahead the safety shield extrapolates obstacles that moved since the previous
    /// scan, s (default 0.25, 0.5 before session 15; 0 = no motion prediction).
    #[arg(long)]
    shield_lookahead_s: Option<f64>,
    /// How long the safety shield remembers still points that dropped below the LiDAR's lowest
    /// beam, s (default 10; 0 = no blind-spot memory).
    #[arg(long)]
    shield_memory_s: Option<f64>,
    /// The margin of the safety shield's second pass, m (default 0.005; 0 with the other two at 0
    /// = the session-3 shield).
    #[arg(long)]
    shield_fallback_margin_m: Option<f64>,
    /// How far ahead the safety shield checks moving obstacles against the robot in time, s:
    /// an action one is predicted to strike is replaced by a better one (default 4, 3 in
    /// sessions 22–32; 0 = no evasion, the shield before session 22).
    #[arg(long)]
    shield_evade_horizon_s: Option<f64>,
    /// Do not let the safety shield's evasion back away from a moving obstacle (an action
    /// outside the paper's four, taken only when a mover strikes it later than every one of
    /// them; the shield before session 23).
    #[arg(long)]
    no_shield_evade_reverse: bool,
    /// How many control steps ahead the safety shield's evasion plans: an action a moving
    /// obstacle is predicted to strike is replaced by the first of the sequence of up to this
    /// many steps that keeps farthest from its predicted path (default 6; 0 = one action held
    /// for the whole horizon, struck latest: with `--shield-evade-horizon-s 3`, the evasion of
    /// sessions 22–32).
    #[arg(long)]
    shield_evade_plan_steps: Option<u32>,
    /// Slowest a moved point counts as a moving obstacle for the safety shield's evasion, m/s
    /// (default 0.045, 0.06 until session 34): below it, a point's motion may be the LiDAR
    /// resampling a still face.
    #[arg(long)]
    shield_mover_min_speed_m_s: Option<f64>,
    /// How far the safety shield grows each moving obstacle's outline over the scan's points
    /// connected to it, m (default 0.25; 0 = the points that moved only, the shield before
    /// session 35).
    #[arg(long)]
    shield_mover_extent_m: Option<f64>,
    /// Do not fit one velocity to each moving obstacle's whole outline: each point keeps its
    /// face's normal velocity (the shield before session 35).
    #[arg(long)]
    no_shield_mover_fit_velocity: bool,
    /// Slowest a moving obstacle's fitted velocity may be for the safety shield to evade it,
    /// m/s (default 0: any; a still face resampled as the robot drives past fits to where it
    /// was).
    #[arg(long)]
    shield_mover_object_min_speed_m_s: Option<f64>,
    /// Do not let a parked robot's planned escape back away (an action outside the paper's
    /// four, searched only where they have no plan; the shield before session 32).
    #[arg(long)]
    no_shield_escape_reverse: bool,
    /// Do not follow a parked robot's planned escape out of the pocket: replan at every
    /// decision and hand control back once an action passes (the shield before session 32).
    #[arg(long)]
    no_shield_escape_follow: bool,
    /// Stay parked when no action passes the swept-footprint check, instead of turning out of
    /// the pocket after 2 s by a turn whose next step alone is clear (the check before session
    /// 5; the shield and Tradition).
    #[arg(long)]
    no_step_fallback: bool,
    /// When parked, do not search a few steps ahead for a way out before the step fallback (the
    /// shield and Tradition of sessions 5–14).
    #[arg(long)]
    no_escape_plan: bool,
}

impl ShieldArgs {
    /// Sets the given flags in `config` (its shield and the swept-footprint check).
    pub(crate) fn apply(&self, config: &mut TaskConfig) {
        let shield = &mut config.shield;
        shield.lookahead_s = self.shield_lookahead_s.unwrap_or(shield.lookahead_s);
        shield.blind_memory_s = self.shield_memory_s.unwrap_or(shield.blind_memory_s);
        shield.fallback_margin_m = self
            .shield_fallback_margin_m
            .unwrap_or(shield.fallback_margin_m);
        shield.evade_horizon_s = self
            .shield_evade_horizon_s
            .unwrap_or(shield.evade_horizon_s);
        shield.evade_reverse &= !self.no_shield_evade_reverse;
        shield.evade_plan_steps = self
            .shield_evade_plan_steps
            .unwrap_or(shield.evade_plan_steps);
        shield.mover_min_speed_m_s = self
            .shield_mover_min_speed_m_s
            .unwrap_or(shield.mover_min_speed_m_s);
        shield.mover_extent_m = self.shield_mover_extent_m.unwrap_or(shield.mover_extent_m);
        shield.mover_fit_velocity &= !self.no_shield_mover_fit_velocity;
        shield.mover_object_min_speed_m_s = self
            .shield_mover_object_min_speed_m_s
            .unwrap_or(shield.mover_object_min_speed_m_s);
        shield.escape_reverse &= !self.no_shield_escape_reverse;
        shield.escape_follow &= !self.no_shield_escape_follow;
        config.vfh.step_fallback &= !self.no_step_fallback;
        if self.no_escape_plan {
            config.vfh.escape_plan_steps = 0;
        }
    }
}

/// The guidance settings on the command line (`gasnav_task::TaskGuidanceConfig`; unset flags
/// keep the task's).
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct GuideArgs {
    /// Path guidance (not in the paper): where the straight way to the goal crosses an obstacle
    /// the LiDAR has seen, grown by this much, m, the guidance image shows the farthest point in
    /// sight along the shortest path round instead of the goal (default 0: off, the goal).
    #[arg(long)]
    path_guidance_m: Option<f64>,
}

impl GuideArgs {
    /// `true` when the path guidance flag was given.
    pub(crate) const fn is_set(&self) -> bool {
        self.path_guidance_m.is_some()
    }

    /// Sets the given flags in `config`.
    pub(crate) fn apply(&self, config: &mut TaskConfig) {
        let guidance = &mut config.guidance;
        guidance.path_inflation_m = self.path_guidance_m.unwrap_or(guidance.path_inflation_m);
    }
}

/// What E shows, on the command line (`gasnav_task::ImageConfig`; unset flags keep the task's).
/// Chosen where a policy runs, whatever its members were trained with.
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct ImageArgs {
    /// E shows every obstacle lower than this as if it were this tall, m (not in the paper;
    /// default 0: off, the paper's E). The learnt policies were trained among the paper's 0.3 m
    /// boxes; 0.3 shows them lower boxes as such boxes. Only the policy's E changes.
    #[arg(long)]
    low_obstacle_height_m: Option<f64>,
}

impl ImageArgs {
    /// Sets the given flags in `config`.
    pub(crate) fn apply(&self, config: &mut TaskConfig) {
        let image = &mut config.image;
        image.low_obstacle_height_m = self
            .low_obstacle_height_m
            .unwrap_or(image.low_obstacle_height_m);
    }
}

/// How an ensemble's members' votes combine, on the command line.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub(crate) struct VoteArgs {
    /// How the actors of an ensemble (`sac`, `raw`) combine their action probabilities: `mean`
    /// or `product` (a product of experts: an action one member rules out is held back;
    /// not in the paper). Default: the ensemble's `ensemble.toml` `vote`, else mean.
    #[arg(long)]
    ensemble_vote: Option<EnsembleVote>,
}

impl VoteArgs {
    /// The rule given on the command line, if any.
    pub(crate) const fn vote(self) -> Option<EnsembleVote> {
        self.ensemble_vote
    }
}

/// Suffix of a method name that puts gasnav-task's swept-footprint safety shield
/// ([`Shielded`]) between the policy and the robot, e.g. `sac+shield`.
pub(crate) const SHIELD_SUFFIX: &str = "+shield";

/// `method` without its [`SHIELD_SUFFIX`].
pub(crate) fn base_method(method: &str) -> &str {
    method.strip_suffix(SHIELD_SUFFIX).unwrap_or(method)
}

/// The trained policies' action selection: a draw from the policy with `sample`, else the
/// likeliest action.
pub(crate) const fn selection(sample: bool) -> ActionSelection {
    if sample {
        ActionSelection::Sample
    } else {
        ActionSelection::Greedy
    }
}

/// Builds the policy called `method` (`tradition`, `greedy`, `random`, or `sac` / `raw`, which
/// load the actor from `checkpoint_dir`), behind the safety shield when the name ends in
/// [`SHIELD_SUFFIX`]. An ensemble's votes combine by `vote`, else by its [`ENSEMBLE_FILE`]'s
/// `vote`, else by their mean.
pub(crate) fn make_policy(
    method: &str,
    config: &TaskConfig,
    checkpoint_dir: Option<&Path>,
    selection: ActionSelection,
    vote: Option<EnsembleVote>,
) -> Result<Box<dyn Policy + Send>> {
    let base = base_method(method);
    let policy = make_base_policy(base, config, checkpoint_dir, selection, vote)?;
    Ok(if base == method {
        policy
    } else {
        Box::new(Shielded::with_guard(
            policy,
            FootprintGuard::new(&config.vfh)?.with_shield(config.shield)?,
        ))
    })
}

fn make_base_policy(
    method: &str,
    config: &TaskConfig,
    checkpoint_dir: Option<&Path>,
    selection: ActionSelection,
    vote: Option<EnsembleVote>,
) -> Result<Box<dyn Policy + Send>> {
    Ok(match method {
        "tradition" => Box::new(TraditionPolicy::new(config.vfh.clone())?),
        "greedy" => Box::new(GreedyPolicy::default()),
        "random" => Box::new(RandomPolicy::new()),
        "sac" | "raw" => {
            let dir =
                checkpoint_dir.context("methods `sac` and `raw` need a checkpoint directory")?;
            let spec = GasSearchEnv::new(config.clone())?.spec();
            let actors = policy_members(dir)?
                .iter()
                .map(|member| {
                    let network: NetworkConfig = serde_json::from_str(
                        &std::fs::read_to_string(member.join("network.json")).with_context(
                            || format!("reading {}/network.json", member.display()),
                        )?,
                    )
                    .with_context(|| format!("parsing {}/network.json", member.display()))?;
                    let path = member.join("actor.safetensors");
                    load_actor(&path, &network, spec, Action::COUNT)
                        .with_context(|| format!("loading {}", path.display()))
                })
                .collect::<Result<Vec<_>>>()?;
            let vote = ensemble_vote(dir, vote)?;
            Box::new(SacPolicy::ensemble(method, actors, selection)?.with_vote(vote))
        }
        other => bail!(
            "unknown method `{other}` (tradition, greedy, random, sac, raw; any with `{SHIELD_SUFFIX}`)"
        ),
    })
}

/// The recording's obstacles for the world's current state.
pub(crate) fn obstacles(world: &World) -> Vec<record::Obstacle> {
    world
        .obstacles()
        .iter()
        .map(|o| match o.shape {
            ObstacleShape::Box { half_x_m, half_y_m } => record::Obstacle::floor_box(
                o.pose.position(),
                Vector3::new(2.0 * half_x_m, 2.0 * half_y_m, o.height_m),
                o.pose.yaw_rad,
            ),
            ObstacleShape::Cylinder { radius_m } => {
                record::Obstacle::floor_cylinder(o.pose.position(), radius_m, o.height_m)
            }
        })
        .collect()
}

/// The concentration map of the env's field over the room at `resolution_m` (`None` without gas).
pub(crate) fn concentration_grid(
    env: &GasSearchEnv,
    resolution_m: f64,
) -> Result<Option<ConcentrationGrid>> {
    let (Some(world), Some(field)) = (env.world(), env.field()) else {
        return Ok(None);
    };
    let room = world.room();
    let min = room.min();
    let width = (room.size_x_m / resolution_m).ceil() as u32;
    let height = (room.size_y_m / resolution_m).ceil() as u32;
    let z = env.config().sensors.height_m;
    Ok(Some(ConcentrationGrid::sample(
        min,
        resolution_m,
        width,
        height,
        |p| field.concentration(&Point3::new(p.x, p.y, z)),
    )?))
}

/// One step record from the env's state (call after reset and after every step).
pub(crate) fn step_record(env: &GasSearchEnv, with_cloud: bool) -> StepRecord {
    let info = env.info();
    let pose = record::Pose2::new(info.pose.x_m, info.pose.y_m, info.pose.yaw_rad);
    let mut step = StepRecord::new(info.step, info.time_s, pose);
    if with_cloud {
        step.cloud_velodyne = env.scan_points().to_vec();
    }
    if let Some(world) = env.world() {
        step.obstacles = obstacles(world);
    }
    step.local_goal_m = Some(info.goal);
    step.gas = GasReadings {
        at_robot: info.concentration,
        ring: info
            .ring
            .iter()
            .map(|r| record::RingSample {
                position_m: r.position,
                concentration: r.concentration,
            })
            .collect(),
        wind_m_s: None,
    };
    if let Some(t) = info.reward {
        for (k, v) in [
            ("yaw", t.yaw),
            ("obstacle", t.obstacle),
            ("guide", t.guide),
            ("step", t.step),
            ("wait", t.wait),
            ("total", t.total),
        ] {
            step.reward.insert(k.to_owned(), v);
        }
    }
    step.reward
        .insert("clearance_m".to_owned(), info.clearance_m);
    if info.goal_changed {
        step.events.push(Event::new(
            EventKind::GoalChange,
            format!("local goal ({:.2}, {:.2}) m", info.goal.x, info.goal.y),
        ));
    }
    match info.outcome {
        Some(EpisodeOutcome::Success) => step.events.push(Event::new(
            EventKind::Success,
            format!("source reached after {} steps", info.step),
        )),
        Some(EpisodeOutcome::Collision) => step
            .events
            .push(Event::new(EventKind::Collision, "collision")),
        Some(EpisodeOutcome::Timeout) => step
            .events
            .push(Event::new(EventKind::Timeout, "step limit reached")),
        None => {}
    }
    step
}

/// Episode metadata for the env's current episode.
pub(crate) fn episode_meta(env: &GasSearchEnv, episode: u32) -> record::EpisodeMeta {
    let info = env.info();
    let source: Point2<f64> = info.source;
    let mut meta = record::EpisodeMeta::new(
        episode,
        info.episode_seed,
        env.config().name.clone(),
        env.config().world.control_period_s,
        Point3::new(source.x, source.y, env.config().sensors.height_m),
    );
    meta.base_link_from_velodyne = *env.lidar_mount();
    meta.robot_radius_m = env.robot().footprint.circumscribed_radius_m();
    meta
}
