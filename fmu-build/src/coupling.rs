//! The coupling recipe of an FMU's documentation page: which output feeds which input
//! between the aerobot, the environment and the controller, from the connections the
//! closed-loop SSP systems are written with ([`crate::connections::closed_loop_connections`]),
//! and what must agree between them.

use std::fmt::Write;

use model_description::xml::escape;

use crate::connections::{closed_loop_connections, AEROBOT_TO_CONTROLLER};

/// The parameters the environment FMU shares with the aerobot by name: the site.
pub fn shared_site() -> Vec<&'static str> {
    environment_variables::table()
        .iter()
        .filter(|e| e.causality == model_description::Causality::Parameter)
        .filter(|e| aerobot_variables::entry(e.name).is_some())
        .map(|e| e.name)
        .collect()
}

fn code_list(names: &[&str]) -> String {
    names.iter().map(|n| format!("<code>{}</code>", escape(n))).collect::<Vec<_>>().join(", ")
}

/// The recipe for the FMU whose component name (its model identifier) is `this`, or
/// nothing for another FMU. `this`'s own variables link to their rows in the page.
pub fn recipe_html(this: &str) -> String {
    let rows: Vec<_> =
        closed_loop_connections().into_iter().filter(|c| c.start.0 == this || c.end.0 == this).collect();
    if rows.is_empty() {
        return String::new();
    }
    let end = |(fmu, var): (&str, &str)| {
        let name = format!("<code>{}.{}</code>", escape(fmu), escape(var));
        if fmu == this {
            format!("<a href=\"#var-{}\">{name}</a>", escape(var))
        } else {
            name
        }
    };
    let mut out = String::from(
        "<h2 id=\"coupling\">Coupling</h2>\n<p>How the aerobot, environment and controller FMUs \
are connected: each output feeds the input on its row at every communication point (the \
connections of the closed-loop SSP systems fmu-build writes, <code>&lt;name&gt;-closed-loop.ssp</code>; \
the hold systems have the aerobot-controller rows only). The rows of this FMU:</p>\n\
<table>\n<tr><th>Output</th><th>Input</th></tr>\n",
    );
    for c in rows {
        let _ = writeln!(out, "<tr><td>{}</td><td>{}</td></tr>", end(c.start), end(c.end));
    }
    out.push_str("</table>\n<p>What must agree:</p>\n<ul>\n");
    let site = code_list(&shared_site());
    let feeds = code_list(AEROBOT_TO_CONTROLLER);
    let _ = writeln!(
        out,
        "<li>aerobot with the environment: the aerobot reads its sun, fluxes, winds and atmosphere \
from its inputs when <code>environment = inputs</code> and <code>external_atmosphere = true</code> \
(the closed-loop systems' aerobot is built with them as start values); the two share the site \
parameters of the same names, which must be equal: {site}. The environment's position starts \
at the aerobot's release point (<code>z0</code>, <code>lat0</code>, <code>lon0</code>).</li>\n\
<li>aerobot with the controller: the controller reads {feeds}; its SP limits are the aerobot \
design's, <code>dP_SP_max</code> its <code>dP_SP_max</code> and <code>dP_SP_min</code> its \
<code>dP_vent_linear</code>, set (bound in the systems) with the target <code>z_target</code>.</li>\n\
<li><code>fmu-build --preset my.toml --out DIR</code> writes the three FMUs of a design point \
and the systems with these connections and values.</li>\n</ul>"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_fmu_has_its_rows_and_the_site_is_shared() {
        let site = shared_site();
        for name in ["planet", "T_offset", "z_ground", "start_utc", "local_solar_time0", "wind_east_ref"] {
            assert!(site.contains(&name), "{name}");
        }
        let aerobot = recipe_html("aerobot");
        assert!(aerobot.contains("<code>environment.P_atm</code></td><td><a href=\"#var-P_atm_in\">"));
        assert!(recipe_html("controller").contains("<a href=\"#var-pump_cmd\"><code>controller.pump_cmd"));
        assert!(recipe_html("environment").contains("<a href=\"#var-lon\"><code>environment.lon"));
        assert_eq!(recipe_html("other"), "");
    }
}
