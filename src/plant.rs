//! The 2-DOF quarter car with a voice-coil motor (VCM) between body and wheel (MODEL.md, "Plant").
//!
//! State `s = [x, x', xw, xw', ia]`, inputs `u = [va, xr]`:
//!
//! ```text
//! mb*x''  = F0 + Ks*(xw - x) + Cs*(xw' - x')
//! mw*xw'' = Kt*(xr - xw) - Ks*(xw - x) - Cs*(xw' - x') - F0
//! La*ia'  = va - ve - Ra*ia,   F0 = kF*ia,   ve = kb*(x' - xw')   (energy-consistent sign)
//! ```
//!
//! The plant is linear time-invariant, so with the inputs held over a step of length `h` it is
//! advanced *exactly* by `s(t+h) = Ad(h)*s(t) + Bd(h)*u` with `[Ad Bd; 0 I] = exp([A B; 0 0]*h)`
//! (Van Loan's augmented matrix exponential). The only error is the Padé/scaling-and-squaring
//! error of the exponential, about 1e-13 relative; `tests/plant_integrator.rs` measures it against
//! fine RK4 for steps from 0.1 ms to 10 ms.

use core::fmt;

use nalgebra::{SMatrix, SVector};

use crate::math::{expm, powi};

/// Index of each state in [`PlantState`]'s vector form.
pub const STATE_NAMES: [&str; 5] =
    ["body_displacement", "body_velocity", "wheel_displacement", "wheel_velocity", "coil_current"];

/// `A`, the plant's 5x5 system matrix.
pub type Mat5 = SMatrix<f64, 5, 5>;
/// `B`, the plant's 5x2 input matrix.
pub type Mat5x2 = SMatrix<f64, 5, 2>;
type Mat7 = SMatrix<f64, 7, 7>;
type Vec5 = SVector<f64, 5>;

/// Which sign the back-EMF `ve` takes (MODEL.md, "Back-EMF sign").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackEmfSign {
    /// `ve = kb*(x' - xw')`: the coil absorbs exactly the mechanical power the motor delivers.
    #[default]
    EnergyConsistent,
    /// `ve = kb*(xw' - x')`, as printed in the paper; the coupling then creates energy.
    Paper,
}

/// Table 1 of the paper, SI units. Displacements are measured from static equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// Sprung (body) mass mb \[kg\].
    pub body_mass: f64,
    /// Unsprung (wheel) mass mw \[kg\].
    pub wheel_mass: f64,
    /// Suspension spring stiffness Ks \[N/m\].
    pub spring_stiffness: f64,
    /// Suspension damping Cs \[N s/m\].
    pub damping: f64,
    /// Tyre stiffness Kt \[N/m\].
    pub tire_stiffness: f64,
    /// Coil inductance La \[H\].
    pub coil_inductance: f64,
    /// Coil resistance Ra \[ohm\].
    pub coil_resistance: f64,
    /// Force constant kF \[N/A\].
    pub force_constant: f64,
    /// Back-EMF constant kb \[V s/m\].
    pub back_emf_constant: f64,
    /// Sign convention of the back-EMF.
    pub back_emf_sign: BackEmfSign,
}

impl Default for PlantParams {
    fn default() -> Self {
        Self {
            body_mass: 5.6,
            wheel_mass: 1.6,
            spring_stiffness: 420.0,
            damping: 40.0,
            tire_stiffness: 48_000.0,
            coil_inductance: 4.2e-3,
            coil_resistance: 5.9,
            force_constant: 8.2,
            back_emf_constant: 8.2,
            back_emf_sign: BackEmfSign::EnergyConsistent,
        }
    }
}

/// The actuator and stroke limits of Table 1 and the bench supply. The plant model itself is
/// linear; these are checked against a run's peaks (see [`crate::metrics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorLimits {
    /// Vp \[V\].
    pub max_voltage: f64,
    /// Ip \[A\].
    pub max_current: f64,
    /// Fp \[N\].
    pub max_force: f64,
    /// S, total motor stroke \[m\]; the suspension deflection must stay within +-S/2.
    pub motor_stroke: f64,
    /// Ls, suspension static stroke \[m\].
    pub suspension_stroke: f64,
}

impl ActuatorLimits {
    /// Table 1 limits.
    pub const TABLE_1: Self = Self {
        max_voltage: 63.4,
        max_current: 10.6,
        max_force: 87.0,
        motor_stroke: 56.3e-3,
        suspension_stroke: 129e-3,
    };
    /// The voltage of the bench's H-bridge supply \[V\].
    pub const BENCH_SUPPLY_VOLTAGE: f64 = 24.0;
}

/// A rejected parameter set: which field and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// Name of the offending parameter (as in the FMU variable names).
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What was expected.
    pub expected: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter {} = {} is invalid: expected {}", self.name, self.value, self.expected)
    }
}

impl core::error::Error for ParamError {}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(name: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError { name, value, expected: "a finite value > 0" })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn require_non_negative(name: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError { name, value, expected: "a finite value >= 0" })
    }
}

/// Checks that a controller's voltage limit, if it has one, is finite and > 0.
pub(crate) fn require_voltage_limit(limit: Option<f64>) -> Result<(), ParamError> {
    limit.map_or(Ok(()), |limit| require_positive("voltage_limit", limit).map(drop))
}

impl PlantParams {
    /// Rejects non-finite or non-physical values (masses, stiffnesses, La, Ra must be > 0;
    /// damping and the motor constants >= 0).
    pub fn validate(&self) -> Result<(), ParamError> {
        require_positive("body_mass", self.body_mass)?;
        require_positive("wheel_mass", self.wheel_mass)?;
        require_non_negative("spring_stiffness", self.spring_stiffness)?;
        require_non_negative("damping", self.damping)?;
        require_positive("tire_stiffness", self.tire_stiffness)?;
        require_positive("coil_inductance", self.coil_inductance)?;
        require_positive("coil_resistance", self.coil_resistance)?;
        require_non_negative("force_constant", self.force_constant)?;
        require_non_negative("back_emf_constant", self.back_emf_constant)?;
        Ok(())
    }

    /// +1 for the energy-consistent back-EMF, -1 for the paper's: `ve = sign*kb*(x' - xw')`.
    fn back_emf_factor(&self) -> f64 {
        match self.back_emf_sign {
            BackEmfSign::EnergyConsistent => 1.0,
            BackEmfSign::Paper => -1.0,
        }
    }
}

/// Plant state, displacements from static equilibrium.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantState {
    /// Body displacement x \[m\].
    pub body_displacement: f64,
    /// Body velocity x' \[m/s\].
    pub body_velocity: f64,
    /// Wheel displacement xw \[m\].
    pub wheel_displacement: f64,
    /// Wheel velocity xw' \[m/s\].
    pub wheel_velocity: f64,
    /// Coil current ia \[A\].
    pub coil_current: f64,
}

impl PlantState {
    /// The state as `[x, x', xw, xw', ia]`.
    pub fn to_array(&self) -> [f64; 5] {
        [self.body_displacement, self.body_velocity, self.wheel_displacement, self.wheel_velocity, self.coil_current]
    }

    /// Inverse of [`PlantState::to_array`].
    pub fn from_array(s: [f64; 5]) -> Self {
        Self {
            body_displacement: s[0],
            body_velocity: s[1],
            wheel_displacement: s[2],
            wheel_velocity: s[3],
            coil_current: s[4],
        }
    }
}

/// Plant inputs, held constant over a step (zero-order hold).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInputs {
    /// Coil voltage va \[V\].
    pub voltage: f64,
    /// Road height under the tyre xr \[m\].
    pub road_height: f64,
}

/// Everything a user of the plant wants to see at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantOutputs {
    /// x \[m\].
    pub body_displacement: f64,
    /// x' \[m/s\].
    pub body_velocity: f64,
    /// x'' \[m/s2\].
    pub body_acceleration: f64,
    /// xw \[m\].
    pub wheel_displacement: f64,
    /// xw' \[m/s\].
    pub wheel_velocity: f64,
    /// xw - x \[m\].
    pub suspension_deflection: f64,
    /// xr - xw \[m\].
    pub tire_deflection: f64,
    /// ia \[A\].
    pub coil_current: f64,
    /// F0 = kF*ia, on the body, upward positive \[N\].
    pub actuator_force: f64,
}

/// Time derivative of the state, written term by term from the equations of motion.
/// (The exact discretisation uses [`system_matrices`]; tests check the two agree.)
pub fn derivatives(p: &PlantParams, s: &PlantState, u: &PlantInputs) -> PlantState {
    let force = p.force_constant * s.coil_current;
    let suspension = p.spring_stiffness * (s.wheel_displacement - s.body_displacement)
        + p.damping * (s.wheel_velocity - s.body_velocity);
    let tire = p.tire_stiffness * (u.road_height - s.wheel_displacement);
    let back_emf = p.back_emf_factor() * p.back_emf_constant * (s.body_velocity - s.wheel_velocity);
    PlantState {
        body_displacement: s.body_velocity,
        body_velocity: (force + suspension) / p.body_mass,
        wheel_displacement: s.wheel_velocity,
        wheel_velocity: (tire - suspension - force) / p.wheel_mass,
        coil_current: (u.voltage - back_emf - p.coil_resistance * s.coil_current) / p.coil_inductance,
    }
}

/// Continuous-time `(A, B)` with `s' = A s + B [va, xr]`.
pub fn system_matrices(p: &PlantParams) -> (SMatrix<f64, 5, 5>, SMatrix<f64, 5, 2>) {
    let (mb, mw, ks, cs, kt) = (p.body_mass, p.wheel_mass, p.spring_stiffness, p.damping, p.tire_stiffness);
    let (la, ra, kf) = (p.coil_inductance, p.coil_resistance, p.force_constant);
    let kb = p.back_emf_factor() * p.back_emf_constant;
    #[rustfmt::skip]
    let a = Mat5::new(
        0.0,      1.0,      0.0,             0.0,      0.0,
        -ks / mb, -cs / mb, ks / mb,         cs / mb,  kf / mb,
        0.0,      0.0,      0.0,             1.0,      0.0,
        ks / mw,  cs / mw,  -(ks + kt) / mw, -cs / mw, -kf / mw,
        0.0,      -kb / la, 0.0,             kb / la,  -ra / la,
    );
    #[rustfmt::skip]
    let b = Mat5x2::new(
        0.0,      0.0,
        0.0,      0.0,
        0.0,      0.0,
        0.0,      kt / mw,
        1.0 / la, 0.0,
    );
    (a, b)
}

/// Component `i` of `A s + B u` (0 x', 1 x'', 2 xw', 3 xw'', 4 ia'), summed in the order the
/// whole product sums it, so bit-identical to it: [`Plant::rate_of`], and the FMU's reads of a
/// rate, before initialisation too.
#[inline(always)] // into the FMU's one-value get: a call there would make every get save registers
pub fn rate_of(a: &Mat5, b: &Mat5x2, s: &PlantState, u: &PlantInputs, i: usize) -> f64 {
    let x = s.to_array();
    // Written out rather than folded: an iterator's fold may stay a call.
    let ax = a[(i, 0)] * x[0] + a[(i, 1)] * x[1] + a[(i, 2)] * x[2] + a[(i, 3)] * x[3] + a[(i, 4)] * x[4];
    ax + (b[(i, 0)] * u.voltage + b[(i, 1)] * u.road_height)
}

/// A step longer than this is discretised as `2^k` halvings of it, squared back up, so that the
/// Padé approximant only ever sees a moderate norm.
pub const MAX_EXACT_STEP: f64 = 1.0;

/// How many discretisations (one per distinct step size) a plant keeps.
const CACHE_SLOTS: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Discretisation {
    step: f64,
    ad: Mat5,
    bd: Mat5x2,
}

/// A step that cannot be taken: its size is not finite and positive, or the state would leave
/// the finite numbers (inputs far beyond anything physical); the state is left unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepError {
    /// The step.
    pub step: f64,
    /// Whether the step was valid but the state would have overflowed.
    pub overflow: bool,
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.overflow {
            write!(
                f,
                "a step of {} s would take the plant state beyond the finite numbers (are the inputs physical?)",
                self.step
            )
        } else {
            write!(f, "step size {} is invalid: expected a finite value > 0", self.step)
        }
    }
}

/// The fastest rate (entry of A or B, 1/s or per input unit) the exact discretisation is used
/// for: the plant's own are below 1e5, so this only refuses parameters no quarter car has, for
/// which the matrix exponential would overflow or not terminate.
pub const MAX_RATE: f64 = 1e12;

impl core::error::Error for StepError {}

/// The quarter-car plant with its exact discretisation cached per step size.
#[derive(Clone, Debug)]
pub struct Plant {
    params: PlantParams,
    a: Mat5,
    b: Mat5x2,
    state: PlantState,
    cache: [Option<Discretisation>; CACHE_SLOTS],
    next_slot: usize,
    /// The slot the last step used.
    last_slot: usize,
}

impl Plant {
    /// A plant at rest in static equilibrium; rejects invalid parameters.
    pub fn new(params: PlantParams) -> Result<Self, ParamError> {
        params.validate()?;
        let (a, b) = system_matrices(&params);
        if let Some(&rate) = a.iter().chain(b.iter()).find(|x| !x.is_finite() || x.abs() > MAX_RATE) {
            return Err(ParamError {
                name: "plant parameters",
                value: rate,
                expected: "masses, stiffnesses and coil constants that give rates below 1e12 (1/s)",
            });
        }
        Ok(Self { params, a, b, state: PlantState::default(), cache: [None; CACHE_SLOTS], next_slot: 0, last_slot: 0 })
    }

    /// The parameters the plant was built with.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// The current state.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// Overwrites the state (e.g. an initial condition).
    pub fn set_state(&mut self, state: PlantState) {
        self.state = state;
    }

    /// Outputs at the current state with the given (held) inputs.
    pub fn outputs(&self, inputs: &PlantInputs) -> PlantOutputs {
        outputs(&self.params, &self.state, inputs)
    }

    /// `s' = A s + B [va, xr]` with the same `A` and `B` the exact step discretises (for Model
    /// Exchange, where the importer's solver integrates this).
    pub fn rate(&self, inputs: &PlantInputs) -> PlantState {
        let u = SVector::<f64, 2>::new(inputs.voltage, inputs.road_height);
        PlantState::from_array((self.a * Vec5::from(self.state.to_array()) + self.b * u).into())
    }

    /// Component `i` of [`Plant::rate`] alone (0 x', 1 x'', 2 xw', 3 xw'', 4 ia'): one row of
    /// `A s + B u`, summed in the order the whole product sums it, so bit-identical to it; an
    /// output that needs one acceleration costs one row, not five.
    pub fn rate_of(&self, i: usize, inputs: &PlantInputs) -> f64 {
        rate_of(&self.a, &self.b, &self.state, inputs, i)
    }

    /// The continuous-time `(A, B)` the plant was built with.
    pub fn system_matrices(&self) -> (&SMatrix<f64, 5, 5>, &SMatrix<f64, 5, 2>) {
        (&self.a, &self.b)
    }

    /// Advances the state by `step` seconds with `inputs` held constant (exact for the LTI plant).
    #[inline] // into the FMU's step: the hot path is a few compares and the product
    pub fn step(&mut self, inputs: &PlantInputs, step: f64) -> Result<(), StepError> {
        // `0 < step <= MAX` is "finite and > 0" in two compares (NaN fails both); LLVM lowers
        // `is_finite()` to a dozen integer instructions.
        if !(step > 0.0 && step <= f64::MAX) {
            return Err(StepError { step, overflow: false });
        }
        let slot = self.discretisation(step);
        // Borrowed from the cache, not copied: the step is a 5x5 and a 5x2 product, nothing more.
        let Some(d) = &self.cache[slot] else { unreachable!("discretisation fills its slot") };
        let u = SVector::<f64, 2>::new(inputs.voltage, inputs.road_height);
        let s: [f64; 5] = (d.ad * Vec5::from(self.state.to_array()) + d.bd * u).into();
        // |x| <= MAX is x.is_finite() in one compare (NaN fails it).
        if !s.iter().all(|x| x.abs() <= f64::MAX) {
            return Err(StepError { step, overflow: true });
        }
        self.state = PlantState::from_array(s);
        Ok(())
    }

    /// The cache slot holding the discretisation for `step`, computed on a miss. The slot of
    /// the previous step is tried first: a fixed-step master hits it at once.
    #[inline]
    fn discretisation(&mut self, step: f64) -> usize {
        if self.cache[self.last_slot].as_ref().is_some_and(|d| d.step == step) {
            return self.last_slot;
        }
        self.other_discretisation(step)
    }

    /// A step size other than the last one's: another cached slot, or a new matrix exponential.
    #[cold]
    #[inline(never)]
    fn other_discretisation(&mut self, step: f64) -> usize {
        if let Some(hit) = self.cache.iter().position(|d| d.as_ref().is_some_and(|d| d.step == step)) {
            self.last_slot = hit;
            return hit;
        }
        let mut halvings = 0;
        let mut base_step = step;
        while base_step > MAX_EXACT_STEP {
            base_step /= 2.0;
            halvings += 1;
        }
        let mut m = Mat7::zeros();
        m.fixed_view_mut::<5, 5>(0, 0).copy_from(&(self.a * base_step));
        m.fixed_view_mut::<5, 2>(0, 5).copy_from(&(self.b * base_step));
        let e = expm(&m);
        let (mut ad, mut bd): (Mat5, Mat5x2) =
            (e.fixed_view::<5, 5>(0, 0).into_owned(), e.fixed_view::<5, 2>(0, 5).into_owned());
        // Two held-input steps of length h make one of length 2h: Ad(2h) = Ad^2, Bd(2h) = Ad*Bd + Bd.
        for _ in 0..halvings {
            bd = ad * bd + bd;
            ad = ad * ad;
        }
        let slot = self.next_slot;
        self.cache[slot] = Some(Discretisation { step, ad, bd });
        self.next_slot = (self.next_slot + 1) % CACHE_SLOTS;
        self.last_slot = slot;
        slot
    }
}

/// Everything observable at state `s` with inputs `u`; only the tyre deflection depends on an
/// input directly (the road height).
pub fn outputs(p: &PlantParams, s: &PlantState, u: &PlantInputs) -> PlantOutputs {
    let rate = derivatives(p, s, u);
    PlantOutputs {
        body_displacement: s.body_displacement,
        body_velocity: s.body_velocity,
        body_acceleration: rate.body_velocity,
        wheel_displacement: s.wheel_displacement,
        wheel_velocity: s.wheel_velocity,
        suspension_deflection: s.wheel_displacement - s.body_displacement,
        tire_deflection: u.road_height - s.wheel_displacement,
        coil_current: s.coil_current,
        actuator_force: p.force_constant * s.coil_current,
    }
}

/// Mechanical, magnetic and tyre energy stored in the plant \[J\] (road held at `road_height`).
pub fn stored_energy(p: &PlantParams, s: &PlantState, road_height: f64) -> f64 {
    let spring = s.wheel_displacement - s.body_displacement;
    let tire = road_height - s.wheel_displacement;
    0.5 * (p.body_mass * powi(s.body_velocity, 2)
        + p.wheel_mass * powi(s.wheel_velocity, 2)
        + p.spring_stiffness * powi(spring, 2)
        + p.tire_stiffness * powi(tire, 2)
        + p.coil_inductance * powi(s.coil_current, 2))
}

/// Power dissipated in the damper and the coil resistance \[W\].
pub fn dissipated_power(p: &PlantParams, s: &PlantState) -> f64 {
    p.damping * powi(s.wheel_velocity - s.body_velocity, 2) + p.coil_resistance * powi(s.coil_current, 2)
}

/// Steady state under constant inputs: ia = va/Ra, xw = xr, x = xr + kF*ia/Ks.
/// Returns `None` when Ks = 0 (no static equilibrium under a constant force).
pub fn steady_state(p: &PlantParams, u: &PlantInputs) -> Option<PlantState> {
    if p.spring_stiffness <= 0.0 {
        return None;
    }
    let current = u.voltage / p.coil_resistance;
    Some(PlantState {
        body_displacement: u.road_height + p.force_constant * current / p.spring_stiffness,
        body_velocity: 0.0,
        wheel_displacement: u.road_height,
        wheel_velocity: 0.0,
        coil_current: current,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// nalgebra's exponential, the reference, exists only with std.
    #[cfg(feature = "std")]
    #[test]
    fn pade_exp_matches_nalgebra_on_the_plant() {
        use crate::math::{Mat7, pade_exp};
        // The plant's augmented matrix at the steps the library uses.
        let plant = Plant::new(PlantParams::default()).unwrap();
        let (a, b) = plant.system_matrices();
        // Measured: 4.5e-15 of the largest entry at 1 ms, growing with the squarings to 1.3e-12 at
        // 1 s; the bounds leave a factor of about two.
        for (h, bound) in [(1e-4, 1e-15), (1e-3, 1e-14), (1e-2, 2e-13), (0.1, 5e-13), (1.0, 3e-12)] {
            let mut m = Mat7::zeros();
            m.fixed_view_mut::<5, 5>(0, 0).copy_from(&(a * h));
            m.fixed_view_mut::<5, 2>(0, 5).copy_from(&(b * h));
            let (ours, theirs) = (pade_exp(&m), m.exp());
            let relative = (ours - theirs).amax() / theirs.amax();
            assert!(relative <= bound, "h = {h}: {relative:e}");
        }
    }

    #[test]
    fn one_row_of_the_rate_is_that_row_of_the_whole_product() {
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        for k in 0..500 {
            let x = f64::from(k);
            plant.set_state(PlantState::from_array([
                1e-3 * x.sin(),
                0.1 * x.cos(),
                -2e-4 * x,
                0.3 * (0.7 * x).sin(),
                x - 250.0,
            ]));
            let u = PlantInputs { voltage: 24.0 * (0.3 * x).cos(), road_height: 0.01 * (0.1 * x).sin() };
            let whole = plant.rate(&u).to_array();
            let rows: [f64; 5] = core::array::from_fn(|i| plant.rate_of(i, &u));
            assert_eq!(rows.map(f64::to_bits), whole.map(f64::to_bits), "k = {k}");
        }
    }

    #[test]
    fn a_step_alternating_between_cached_sizes_uses_the_right_discretisation() {
        let [mut alternating, mut first, mut second] = [(); 3].map(|()| Plant::new(PlantParams::default()).unwrap());
        let u = PlantInputs { voltage: 2.0, road_height: 0.001 };
        for _ in 0..50 {
            alternating.step(&u, 1e-3).unwrap();
            alternating.step(&u, 4e-3).unwrap();
        }
        // The same sequence, the two sizes' discretisations computed fresh each time.
        for _ in 0..50 {
            first.cache = [None; CACHE_SLOTS];
            first.step(&u, 1e-3).unwrap();
            first.cache = [None; CACHE_SLOTS];
            first.step(&u, 4e-3).unwrap();
        }
        // The same sequence of sizes in a plant that also saw 3 other sizes in between.
        for h in [2e-3, 5e-3, 7e-3] {
            second.step(&PlantInputs { voltage: 0.0, road_height: 0.0 }, h).unwrap();
        }
        second.state = PlantState::default();
        for _ in 0..50 {
            second.step(&u, 1e-3).unwrap();
            second.step(&u, 4e-3).unwrap();
        }
        assert_eq!(alternating.state().to_array().map(f64::to_bits), first.state().to_array().map(f64::to_bits));
        assert_eq!(second.state().to_array().map(f64::to_bits), first.state().to_array().map(f64::to_bits));
    }

    #[test]
    fn matrices_agree_with_the_equations_of_motion() {
        for sign in [BackEmfSign::EnergyConsistent, BackEmfSign::Paper] {
            let p = PlantParams { back_emf_sign: sign, ..PlantParams::default() };
            let (a, b) = system_matrices(&p);
            let s = PlantState::from_array([0.01, -0.3, 0.002, 0.7, 1.5]);
            let u = PlantInputs { voltage: 3.0, road_height: 0.004 };
            let via_matrices = a * Vec5::from(s.to_array()) + b * SVector::<f64, 2>::new(3.0, 0.004);
            let direct = derivatives(&p, &s, &u).to_array();
            for i in 0..5 {
                assert!((via_matrices[i] - direct[i]).abs() <= 1e-12 * direct[i].abs().max(1.0));
            }
        }
    }

    #[test]
    fn invalid_parameters_and_steps_are_rejected() {
        let bad = PlantParams { wheel_mass: f64::NAN, ..PlantParams::default() };
        assert_eq!(Plant::new(bad).unwrap_err().name, "wheel_mass");
        let bad = PlantParams { damping: -1.0, ..PlantParams::default() };
        assert_eq!(Plant::new(bad).unwrap_err().name, "damping");
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        for step in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(plant.step(&PlantInputs::default(), step).is_err());
        }
    }

    #[test]
    fn long_steps_are_split_and_stay_finite() {
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        let u = PlantInputs { voltage: 1.0, road_height: 0.0 };
        let expected = steady_state(plant.params(), &u).unwrap();
        for step in [1e4, 1e300] {
            plant.set_state(PlantState::default());
            plant.step(&u, step).unwrap();
            let got = plant.state().to_array();
            for (g, e) in got.iter().zip(expected.to_array()) {
                assert!((g - e).abs() < 1e-12 * e.abs().max(1.0), "{got:?} vs {expected:?}");
            }
        }
    }

    /// Found by fmi_host's fuzzer: parameters that pass the sign checks but give absurd rates
    /// made the matrix exponential spin, and absurd inputs gave non-finite states silently.
    #[test]
    fn absurd_parameters_and_inputs_are_refused_not_computed() {
        for params in [
            PlantParams { back_emf_constant: 1.13e86, ..PlantParams::default() },
            PlantParams { force_constant: 1.525e117, ..PlantParams::default() },
            PlantParams { coil_inductance: 5e-324, ..PlantParams::default() },
        ] {
            assert_eq!(Plant::new(params).unwrap_err().name, "plant parameters");
        }
        let mut plant = Plant::new(PlantParams::default()).unwrap();
        let before = *plant.state();
        let err = plant.step(&PlantInputs { voltage: 0.0, road_height: -1.797e308 }, 1e-3).unwrap_err();
        assert!(err.overflow && err.to_string().contains("beyond the finite numbers"), "{err}");
        assert_eq!(*plant.state(), before, "the state is kept");
    }
}
