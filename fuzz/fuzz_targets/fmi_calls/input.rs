//! The fuzzed input of fmi_calls: where a sequence starts and the calls, with their
//! arguments, as `Arbitrary` types.

use arbitrary::Arbitrary;

/// A fuzzed pointer to an instance or to an FMU state: the n-th the harness holds (modulo
/// their number), NULL, or a pointer to memory that is neither (the harness's own buffer).
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Ref {
    Slot(u8),
    Null,
    Foreign,
}

/// An instance argument.
pub type Handle = Ref;
/// An FMU state argument.
pub type StateRef = Ref;

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Vr {
    /// The n-th variable of the table (modulo its length).
    Known(u16),
    Raw(u32),
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Array {
    /// A real array of n elements (n at most 64), passed with length `len` <= n.
    Given { n: u8, len: u8 },
    /// NULL with a length.
    Null(u16),
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Arbitrary, Debug)]
pub enum Op {
    GetTypesPlatform,
    GetVersion,
    Instantiate {
        venus: bool,
        name: Option<Vec<u8>>,
        fmu_type: u32,
        guid: GuidArg,
        location: LocArg,
        callbacks: CbArg,
        visible: i32,
        logging: i32,
    },
    FreeInstance(Handle),
    SetDebugLogging {
        h: Handle,
        on: i32,
        categories: Option<Vec<Vec<u8>>>,
        n_extra: u8,
    },
    SetupExperiment {
        h: Handle,
        tol_defined: i32,
        tol: f64,
        start: f64,
        stop_defined: i32,
        stop: f64,
    },
    EnterInitializationMode(Handle),
    ExitInitializationMode(Handle),
    Terminate(Handle),
    Reset(Handle),
    Get(Access),
    Set {
        access: Access,
        reals: Vec<f64>,
        ints: Vec<i32>,
        strings: Vec<Vec<u8>>,
        long_string: u16,
    },
    GetFmuState {
        h: Handle,
        into: Option<StateRef>,
    },
    SetFmuState {
        h: Handle,
        s: StateRef,
    },
    FreeFmuState {
        h: Handle,
        s: Option<StateRef>,
    },
    SerializedSize {
        h: Handle,
        s: StateRef,
        null_size: bool,
    },
    Serialize {
        h: Handle,
        s: StateRef,
        size_delta: i8,
        null_buffer: bool,
    },
    Deserialize {
        h: Handle,
        bytes: Vec<u8>,
        from_snapshot: bool,
        null_state: bool,
    },
    GetDirectionalDerivative {
        h: Handle,
        n_unknown: u8,
        n_known: u8,
    },
    SetRealInputDerivatives {
        h: Handle,
        n: u8,
    },
    GetRealOutputDerivatives {
        h: Handle,
        n: u8,
    },
    DoStep {
        h: Handle,
        at_time: bool,
        t: f64,
        step: StepArg,
        no_set_prior: i32,
    },
    CancelStep(Handle),
    GetStatus {
        h: Handle,
        kind: u32,
        null_value: bool,
        ty: u8,
    },
}

/// The arguments every fmi2Get*/fmi2Set* call has: the instance, the type, the value
/// references (or NULL) and the values array.
#[derive(Arbitrary, Debug)]
pub struct Access {
    pub h: Handle,
    pub ty: Ty,
    pub vrs: Vec<Vr>,
    pub vr_null: bool,
    pub values: Array,
}

#[derive(Arbitrary, Debug)]
pub enum GuidArg {
    Right,
    Null,
    Other(Vec<u8>),
}

#[derive(Arbitrary, Debug)]
pub enum LocArg {
    Right,
    Null,
    Other(Vec<u8>),
}

#[derive(Arbitrary, Debug)]
pub enum CbArg {
    Logger,
    NullStruct,
    NullLogger,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum StepArg {
    Small(u8),
    Raw(f64),
}

/// Where a sequence starts, so that short inputs reach every call-sequence state.
#[derive(Arbitrary, Debug)]
pub enum Start {
    /// No instance.
    Nothing,
    /// One instance, just instantiated.
    Instantiated { venus: bool },
    /// One instance after initialization and three steps (a saved state restored).
    Stepping { venus: bool },
}

#[derive(Arbitrary, Debug)]
pub struct Input {
    pub start: Start,
    pub ops: Vec<Op>,
}
