//! The blackboard: one slot per name of every tree call, resolved when the tree is
//! compiled, plus the program's shared `global` map and the `clock`.
//!
//! A slot is empty until something binds it. Each tree call owns a range of slots (its
//! parameters, its `-> name` bindings, its `for` variables), cleared when the call starts,
//! so a subtree sees only its own names, by value.

use rhai::{Dynamic, Map};

use crate::clock::Time;

/// Where a name's value lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotRef {
    /// A name of a tree call.
    Local(u32),
    /// `global`: the program's shared map.
    Global,
    /// `clock`: the simulated time, as a map.
    Clock,
}

pub struct Blackboard {
    slots: Vec<Option<Dynamic>>,
    /// Shared, so that a script writing `global.x` writes the one map.
    global: Dynamic,
    clock: Dynamic,
    clock_at: Option<Time>,
    /// Time of day at the start of the run, in seconds after midnight.
    start_of_day: f64,
}

impl Blackboard {
    pub(crate) fn new(slots: usize) -> Blackboard {
        Blackboard {
            slots: vec![None; slots],
            global: Dynamic::from_map(Map::new()).into_shared(),
            clock: Dynamic::UNIT,
            clock_at: None,
            start_of_day: 0.0,
        }
    }

    pub(crate) fn set_start_of_day(&mut self, seconds: f64) {
        self.start_of_day = seconds;
        self.clock_at = None;
    }

    #[inline]
    pub(crate) fn local(&self, slot: u32) -> Option<&Dynamic> {
        self.slots.get(slot as usize).and_then(Option::as_ref)
    }

    #[inline]
    pub(crate) fn set_local(&mut self, slot: u32, value: Dynamic) {
        if let Some(cell) = self.slots.get_mut(slot as usize) {
            *cell = Some(value);
        }
    }

    /// Sets a slot to a number or a bool from the native path, in place when it already
    /// holds one of the same type (a fresh `Dynamic` moved into the slot stalls the CPU on
    /// its partial stores, measured at half the time of a W4 leaf).
    #[inline]
    pub(crate) fn set_native(&mut self, slot: u32, value: crate::native::Value) {
        use crate::native::Value;
        let Some(cell) = self.slots.get_mut(slot as usize) else { return };
        if let Some(current) = cell.as_mut() {
            let written = match value {
                Value::Int(i) => current.write_lock::<i64>().map(|mut v| *v = i).is_some(),
                Value::Float(f) => current.write_lock::<f64>().map(|mut v| *v = f).is_some(),
                Value::Bool(b) => current.write_lock::<bool>().map(|mut v| *v = b).is_some(),
            };
            if written {
                return;
            }
        }
        *cell = Some(match value {
            Value::Int(i) => Dynamic::from_int(i),
            Value::Float(f) => Dynamic::from_float(f),
            Value::Bool(b) => Dynamic::from_bool(b),
        });
    }

    pub(crate) fn clear_local(&mut self, slot: u32) {
        if let Some(cell) = self.slots.get_mut(slot as usize) {
            *cell = None;
        }
    }

    pub(crate) fn clear_range(&mut self, start: u32, len: u32) {
        let (start, end) = (start as usize, (start + len) as usize);
        if let Some(cells) = self.slots.get_mut(start..end) {
            cells.iter_mut().for_each(|cell| *cell = None);
        }
    }

    /// The value of a name, or `None` when it is not set.
    pub(crate) fn get(&mut self, slot: SlotRef, now: Time) -> Option<Dynamic> {
        match slot {
            SlotRef::Local(i) => self.local(i).cloned(),
            SlotRef::Global => Some(self.global.clone()),
            SlotRef::Clock => Some(self.clock(now)),
        }
    }

    pub(crate) fn set_global(&mut self, name: &str, value: Dynamic) {
        if let Some(mut map) = self.global.write_lock::<Map>() {
            map.insert(name.into(), value);
        }
    }

    /// `global` as a map, for reading in tests and by the REPL.
    pub fn global(&self) -> Map {
        self.global.read_lock::<Map>().map(|m| m.clone()).unwrap_or_default()
    }

    /// `clock`: `seconds` since the start of the run, and the time of day as `hh_mm`
    /// ("09:05") and `hh_mm_ss`. Rebuilt only when the time has moved.
    fn clock(&mut self, now: Time) -> Dynamic {
        if self.clock_at != Some(now) {
            let seconds = now.as_secs_f64();
            let of_day = (self.start_of_day + seconds).rem_euclid(86_400.0) as u64;
            let (h, m, s) = (of_day / 3600, of_day / 60 % 60, of_day % 60);
            let mut map = Map::new();
            map.insert("seconds".into(), Dynamic::from_float(seconds));
            map.insert("hh_mm".into(), Dynamic::from(format!("{h:02}:{m:02}")));
            map.insert("hh_mm_ss".into(), Dynamic::from(format!("{h:02}:{m:02}:{s:02}")));
            self.clock = Dynamic::from_map(map);
            self.clock_at = Some(now);
        }
        self.clock.clone()
    }
}
