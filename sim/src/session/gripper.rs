//! Gripper events: a command is issued when its phase begins and acknowledged when the
//! fingers reach the commanded width or stop on an object.

use robots::GripperState;
use semantics::topology::GripperCommand;

use crate::report::EventReport;

/// Fingers within this of the target width have reached it (m).
const REACHED: f64 = 2e-3;
/// Fingers opening or closing slower than this are still (m/s).
const STILL_SPEED: f64 = 0.01;
/// Fingers that have not moved for this long, this long after the command, are blocked (s).
const BLOCKED_AFTER: f64 = 0.3;
const STILL_FOR: f64 = 0.2;

/// A command not yet acknowledged.
#[derive(Clone, Copy, Debug)]
struct Pending {
    relation: usize,
    issued: f64,
    /// The opening commanded (m).
    target: f64,
    /// When the width last changed (s).
    changed: f64,
}

/// The gripper's events and the one in flight.
#[derive(Debug)]
pub(super) struct Gripper {
    pending: Option<Pending>,
    last_width: f64,
    /// The width change in one control period below which the fingers are still (m).
    still_step: f64,
    /// The actuator command last given.
    pub commanded: f64,
    open: GripperState,
    closed: GripperState,
    /// Every event issued, in order.
    pub events: Vec<EventReport>,
}

impl Gripper {
    /// A gripper stepped every `dt` seconds, open at the start.
    pub fn new(gripper: &robots::Gripper, dt: f64) -> Gripper {
        Gripper {
            pending: None,
            last_width: gripper.open.width,
            still_step: STILL_SPEED * dt,
            commanded: gripper.open.command,
            open: gripper.open,
            closed: gripper.closed,
            events: Vec::new(),
        }
    }

    /// Issues the event of relation `relation` (id `id`) at time `t`; gives the state to
    /// command.
    pub fn issue(
        &mut self,
        (relation, id): (usize, &str),
        command: GripperCommand,
        t: f64,
    ) -> GripperState {
        let state = if command == GripperCommand::Open {
            self.open
        } else {
            self.closed
        };
        self.commanded = state.command;
        self.pending = Some(Pending {
            relation,
            issued: t,
            target: state.width,
            changed: t,
        });
        self.events.push(EventReport {
            id: id.to_string(),
            command: format!("{command:?}").to_lowercase(),
            issued: t,
            acknowledged: None,
            width: None,
        });
        state
    }

    /// After a physics step at time `t`: the relation whose event is acknowledged now.
    pub fn update(&mut self, width: f64, t: f64) -> Option<usize> {
        let moved = (width - self.last_width).abs() > self.still_step;
        self.last_width = width;
        let p = self.pending.as_mut()?;
        if moved {
            p.changed = t;
        }
        let reached = (width - p.target).abs() < REACHED;
        let blocked = t - p.issued > BLOCKED_AFTER && t - p.changed > STILL_FOR;
        if !(reached || blocked) {
            return None;
        }
        let relation = p.relation;
        self.pending = None;
        if let Some(ev) = self
            .events
            .iter_mut()
            .rev()
            .find(|ev| ev.acknowledged.is_none())
        {
            ev.acknowledged = Some(t);
            ev.width = Some(width);
        }
        Some(relation)
    }
}
