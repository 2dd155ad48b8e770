//! The calls into libsumo: start and close, one step, subscriptions, and the
//! per-vehicle commands the backend uses. Each call names itself in its error.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::error::{BridgeError, PyContext};

/// What a subscription reports for one vehicle.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Raw {
    /// Numeric id.
    pub id: u32,
    /// Front bumper position.
    pub front: (f64, f64),
    /// SUMO angle: degrees clockwise from north.
    pub angle_deg: f64,
    /// Speed.
    pub speed_mps: f64,
    /// Lane id (`road_1`, `:c_3_0`, …).
    pub lane_id: String,
    /// Lane index on its edge.
    pub lane_index: i64,
    /// Edge id.
    pub road_id: String,
}

/// A started libsumo simulation.
pub(crate) struct Libsumo {
    module: Py<PyAny>,
    vehicle: Py<PyAny>,
    simulation: Py<PyAny>,
    vars: Py<PyList>,
    codes: Codes,
}

#[derive(Clone, Copy)]
struct Codes {
    position: i64,
    angle: i64,
    speed: i64,
    lane_id: i64,
    lane_index: i64,
    road_id: i64,
    departed: i64,
}

impl Libsumo {
    /// `libsumo.start(args)`, then a subscription to departures.
    pub(crate) fn start(args: &[String]) -> Result<Libsumo, BridgeError> {
        Python::attach(|py| {
            let module = py.import("libsumo").py_context(py, "import libsumo")?;
            let constants = module
                .getattr("constants")
                .py_context(py, "libsumo.constants")?;
            let code = |name: &str| -> Result<i64, BridgeError> {
                constants
                    .getattr(name)
                    .and_then(|c| c.extract::<i64>())
                    .py_context(py, &format!("libsumo.constants.{name}"))
            };
            let codes = Codes {
                position: code("VAR_POSITION")?,
                angle: code("VAR_ANGLE")?,
                speed: code("VAR_SPEED")?,
                lane_id: code("VAR_LANE_ID")?,
                lane_index: code("VAR_LANE_INDEX")?,
                road_id: code("VAR_ROAD_ID")?,
                departed: code("VAR_DEPARTED_VEHICLES_IDS")?,
            };
            module
                .call_method1("start", (args.to_vec(),))
                .py_context(py, "libsumo.start")?;
            let vehicle = module
                .getattr("vehicle")
                .py_context(py, "libsumo.vehicle")?;
            let simulation = module
                .getattr("simulation")
                .py_context(py, "libsumo.simulation")?;
            simulation
                .call_method1("subscribe", (vec![codes.departed],))
                .py_context(py, "libsumo.simulation.subscribe")?;
            let vars = PyList::new(
                py,
                [
                    codes.position,
                    codes.angle,
                    codes.speed,
                    codes.lane_id,
                    codes.lane_index,
                    codes.road_id,
                ],
            )
            .py_context(py, "subscription variables")?;
            Ok(Libsumo {
                module: module.into_any().unbind(),
                vehicle: vehicle.unbind(),
                simulation: simulation.unbind(),
                vars: vars.unbind(),
                codes,
            })
        })
    }

    /// One `simulationStep`, subscribing every vehicle that departed in it.
    pub(crate) fn step(&self) -> Result<(), BridgeError> {
        Python::attach(|py| {
            let simulation = self.simulation.bind(py);
            self.module
                .bind(py)
                .call_method0("simulationStep")
                .py_context(py, "libsumo.simulationStep")?;
            let results = simulation
                .call_method0("getSubscriptionResults")
                .py_context(py, "libsumo.simulation.getSubscriptionResults")?;
            let departed = results
                .get_item(self.codes.departed)
                .py_context(py, "departed vehicles")?;
            let vehicle = self.vehicle.bind(py);
            for id in departed.try_iter().py_context(py, "departed vehicles")? {
                let id = id.py_context(py, "departed vehicle id")?;
                vehicle
                    .call_method1("subscribe", (id, self.vars.bind(py)))
                    .py_context(py, "libsumo.vehicle.subscribe")?;
            }
            Ok(())
        })
    }

    /// Every subscribed vehicle, in one call.
    pub(crate) fn vehicles(&self) -> Result<Vec<Raw>, BridgeError> {
        Python::attach(|py| {
            let all = self
                .vehicle
                .bind(py)
                .call_method0("getAllSubscriptionResults")
                .py_context(py, "libsumo.vehicle.getAllSubscriptionResults")?;
            let all = all.cast_into::<PyDict>().map_err(|e| {
                BridgeError::Python(crate::PythonError::new(
                    "libsumo.vehicle.getAllSubscriptionResults",
                    "TypeError",
                    e.to_string(),
                    String::new(),
                ))
            })?;
            let mut out = Vec::with_capacity(all.len());
            let c = self.codes;
            for (key, values) in all.iter() {
                let parsed: PyResult<Raw> = (|| {
                    let id: String = key.extract()?;
                    let get = |code: i64| values.get_item(code);
                    let pos = get(c.position)?;
                    let pos = pos.cast::<PyTuple>()?;
                    Ok(Raw {
                        id: id.parse().unwrap_or(u32::MAX),
                        front: (pos.get_item(0)?.extract()?, pos.get_item(1)?.extract()?),
                        angle_deg: get(c.angle)?.extract()?,
                        speed_mps: get(c.speed)?.extract()?,
                        lane_id: get(c.lane_id)?.extract()?,
                        lane_index: get(c.lane_index)?.extract()?,
                        road_id: get(c.road_id)?.extract()?,
                    })
                })();
                out.push(parsed.py_context(py, "reading a vehicle subscription")?);
            }
            Ok(out)
        })
    }

    /// Calls `libsumo.<domain>.<name>(*args)`.
    pub(crate) fn call<A>(&self, domain: &str, name: &str, args: A) -> Result<(), BridgeError>
    where
        A: for<'py> pyo3::call::PyCallArgs<'py>,
    {
        Python::attach(|py| {
            let context = format!("libsumo.{domain}.{name}");
            self.module
                .bind(py)
                .getattr(domain)
                .and_then(|d| d.call_method1(name, args))
                .py_context(py, &context)
                .map(drop)
        })
    }

    /// `libsumo.edge.getLaneNumber(edge)`.
    pub(crate) fn lane_count(&self, edge: &str) -> Result<i64, BridgeError> {
        Python::attach(|py| {
            self.module
                .bind(py)
                .getattr("edge")
                .and_then(|d| d.call_method1("getLaneNumber", (edge,)))
                .and_then(|n| n.extract::<i64>())
                .py_context(py, "libsumo.edge.getLaneNumber")
        })
    }

    /// `libsumo.close()` of whatever simulation is running, if any.
    pub(crate) fn close_any() -> Result<(), BridgeError> {
        Python::attach(|py| {
            let module = py.import("libsumo").py_context(py, "import libsumo")?;
            let running = module
                .getattr("simulation")
                .and_then(|s| s.call_method0("isLoaded"))
                .and_then(|l| l.extract::<bool>())
                .py_context(py, "libsumo.simulation.isLoaded")?;
            if running {
                module
                    .call_method0("close")
                    .py_context(py, "libsumo.close")?;
            }
            Ok(())
        })
    }

    /// `libsumo.close()`.
    pub(crate) fn close(&self) -> Result<(), BridgeError> {
        Python::attach(|py| {
            self.module
                .bind(py)
                .call_method0("close")
                .py_context(py, "libsumo.close")
                .map(drop)
        })
    }
}
