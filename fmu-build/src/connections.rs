//! The connections between the FMUs of a system, declared once: the SSP writer
//! (`ssp`) writes them, the FMUs' documentation (`coupling`) lists them.

/// A connection `start.connector -> end.connector`; an empty element is the system itself
/// (a system input connector, which a master may drive).
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub start: (&'static str, &'static str),
    pub end: (&'static str, &'static str),
}

pub fn connect(start: (&'static str, &'static str), end: (&'static str, &'static str)) -> Connection {
    Connection { start, end }
}

/// The environment FMU's outputs and the aerobot inputs they feed (the names differ only
/// for the atmosphere, which the aerobot reads as `*_in` inputs).
pub const ENVIRONMENT_TO_AEROBOT: &[(&str, &str)] = &[
    ("E_solar_direct", "E_solar_direct"),
    ("E_solar_down", "E_solar_down"),
    ("E_solar_up", "E_solar_up"),
    ("E_ir_up", "E_ir_up"),
    ("E_ir_down", "E_ir_down"),
    ("sun_zenith", "sun_zenith"),
    ("wind_east", "wind_east"),
    ("wind_north", "wind_north"),
    ("wind_up", "wind_up"),
    ("P_atm", "P_atm_in"),
    ("T_atm", "T_atm_in"),
    ("dTdz_atm", "dTdz_atm_in"),
];

/// The aerobot's position, which the environment is evaluated at.
pub const AEROBOT_TO_ENVIRONMENT: &[&str] = &["z", "lat", "lon"];

/// The aerobot <-> controller loop.
pub const AEROBOT_TO_CONTROLLER: &[&str] = &["z", "dP_SP"];
pub const CONTROLLER_TO_AEROBOT: &[&str] = &["pump_cmd", "vent_cmd"];

/// The aerobot <-> controller connections, both ways.
pub fn loop_connections() -> Vec<Connection> {
    let mut c: Vec<Connection> =
        AEROBOT_TO_CONTROLLER.iter().map(|v| connect(("aerobot", v), ("controller", v))).collect();
    c.extend(CONTROLLER_TO_AEROBOT.iter().map(|v| connect(("controller", v), ("aerobot", v))));
    c
}

/// Every connection of the closed loop: the aerobot-controller loop, then the environment's.
pub fn closed_loop_connections() -> Vec<Connection> {
    let mut connections = loop_connections();
    connections
        .extend(ENVIRONMENT_TO_AEROBOT.iter().map(|(e, a)| connect(("environment", e), ("aerobot", a))));
    connections.extend(AEROBOT_TO_ENVIRONMENT.iter().map(|v| connect(("aerobot", v), ("environment", v))));
    connections
}
