//! `Tee`: one recorder that hands everything to several (the CSV frame keeper and
//! the Rerun recorder of one run, say).

use sim::{AgentId, Frame, Size};
use stack::closed_loop::Control;
use stack::monitor::MonitorStep;
use stack::record::{Event, Recorder, RunInfo};

/// A recorder that hands everything to several others.
pub struct Tee<'r>(pub Vec<&'r mut dyn Recorder>);

impl Recorder for Tee<'_> {
    fn start(&mut self, info: &RunInfo) {
        self.0.iter_mut().for_each(|r| r.start(info));
    }
    fn agent(&mut self, id: AgentId, size: Size) {
        self.0.iter_mut().for_each(|r| r.agent(id, size));
    }
    fn frame(&mut self, frame: &Frame) {
        self.0.iter_mut().for_each(|r| r.frame(frame));
    }
    fn monitor(&mut self, time_s: f64, step: &MonitorStep) {
        self.0.iter_mut().for_each(|r| r.monitor(time_s, step));
    }
    fn control(&mut self, time_s: f64, control: Control, accel_mps2: f64) {
        self.0
            .iter_mut()
            .for_each(|r| r.control(time_s, control, accel_mps2));
    }
    fn event(&mut self, time_s: f64, event: &Event) {
        self.0.iter_mut().for_each(|r| r.event(time_s, event));
    }
}
