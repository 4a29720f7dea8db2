//! What the goal HMM observes of a tracked person: the cell of a grid laid over the room
//! that they are in, and the sector their heading falls in, as one symbol.
//!
//! A cell alone says where someone is, not where they are going; the heading sector tells
//! a person passing the coffee table on their way to the bookshelf from one who is
//! arriving at it. A person standing still (slower than `moving_above`) gets a sector of
//! their own, so that stopping at a goal is an observation too.

use std::f64::consts::TAU;

/// How a room is cut into symbols.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// The room's size, metres; its lower-left corner is the world's origin.
    pub width: f64,
    pub depth: f64,
    /// The side of a cell, metres.
    pub cell: f64,
    /// How many heading sectors (plus one for standing still).
    pub sectors: usize,
    /// Slower than this (m/s) is standing still.
    pub moving_above: f64,
}

/// Why a symbol could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObservationError {
    #[error("the cell side and the room must be above 0 m and the sectors at least 1")]
    BadGrid,
    #[error("({x:.2}, {y:.2}) is outside the {width} × {depth} m room")]
    Outside { x: f64, y: f64, width: f64, depth: f64 },
}

impl Observation {
    /// Whether the grid can make symbols at all.
    pub fn check(&self) -> Result<(), ObservationError> {
        let valid = self.cell > 0.0 && self.width > 0.0 && self.depth > 0.0 && self.sectors > 0;
        let finite = self.cell.is_finite() && self.width.is_finite() && self.depth.is_finite();
        if valid && finite && self.moving_above.is_finite() {
            Ok(())
        } else {
            Err(ObservationError::BadGrid)
        }
    }

    pub fn columns(&self) -> usize {
        (self.width / self.cell).ceil().max(1.0) as usize
    }

    pub fn rows(&self) -> usize {
        (self.depth / self.cell).ceil().max(1.0) as usize
    }

    /// How many symbols there are.
    pub fn symbols(&self) -> usize {
        self.columns() * self.rows() * (self.sectors + 1)
    }

    /// The symbol for a person at `(x, y)` moving with `velocity` (m/s).
    pub fn symbol(&self, x: f64, y: f64, velocity: (f64, f64)) -> Result<usize, ObservationError> {
        self.check()?;
        if !(x.is_finite() && y.is_finite() && (0.0..=self.width).contains(&x) && (0.0..=self.depth).contains(&y)) {
            return Err(ObservationError::Outside { x, y, width: self.width, depth: self.depth });
        }
        let column = ((x / self.cell) as usize).min(self.columns() - 1);
        let row = ((y / self.cell) as usize).min(self.rows() - 1);
        let (vx, vy) = velocity;
        let sector = if vx.hypot(vy) > self.moving_above {
            let angle = vy.atan2(vx).rem_euclid(TAU);
            // sector 0 is centred on +x
            (((angle / TAU) * self.sectors as f64 + 0.5) as usize) % self.sectors
        } else {
            self.sectors
        };
        Ok((row * self.columns() + column) * (self.sectors + 1) + sector)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn living_room() -> Observation {
        Observation { width: 8.0, depth: 6.0, cell: 0.5, sectors: 8, moving_above: 0.2 }
    }

    #[test]
    fn cells_and_sectors_make_distinct_symbols_and_standing_is_its_own() {
        let o = living_room();
        assert_eq!(o.symbols(), 16 * 12 * 9);
        let east = o.symbol(1.2, 1.2, (1.0, 0.0)).unwrap();
        let north = o.symbol(1.2, 1.2, (0.0, 1.0)).unwrap();
        let still = o.symbol(1.2, 1.2, (0.05, 0.0)).unwrap();
        let next_cell = o.symbol(1.7, 1.2, (1.0, 0.0)).unwrap();
        assert_eq!(north - east, 2, "a quarter turn is two of eight sectors");
        assert_eq!(still - east, 8);
        assert_eq!(next_cell - east, 9);
        // just below +x and just above are the same sector
        assert_eq!(o.symbol(1.2, 1.2, (1.0, -0.1)).unwrap(), east);
        // the far edge belongs to the last cell
        assert_eq!(o.symbol(8.0, 6.0, (0.0, 0.0)).unwrap(), o.symbols() - 1);
        assert!(o.symbol(8.1, 1.0, (0.0, 0.0)).is_err());
        assert!(o.symbol(f64::NAN, 1.0, (0.0, 0.0)).is_err());
        assert_eq!(Observation { cell: 0.0, ..o }.symbol(1.0, 1.0, (0.0, 0.0)), Err(ObservationError::BadGrid));
    }
}
