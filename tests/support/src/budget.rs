//! How decisive the reference must be over a property's run.
//!
//! The [`reference`](crate::reference) is only as strong as it is
//! decisive: one that called every pixel an edge would pass any image. A
//! property that checks images against it charges each image's edge
//! pixels to an [`EdgeBudget`], which fails the case once the images
//! checked so far are, on average, more edge than the property's
//! measured share allows.
//!
//! Each image counts alike, whatever its size. A bound on the share of
//! all *pixels* checked, as these were first written, let two 48 x 48
//! images that are rightly all edge (the eye on a sphere) outweigh a
//! hundred small ones, and failed about one run in ten (the colour
//! properties one in thirty).

use std::sync::Mutex;

use proptest::prop_assert;
use proptest::test_runner::TestCaseError;

/// Images' worth of edge share a run-wide bound forgives on top of its
/// mean, so that a few images that are rightly all edge early in a run do
/// not fail it. In the six runs of 1,000 cases the budgets of
/// `tests/properties.rs` were measured in, no property's tally came
/// within 25 images' worth of its bound (the closest: the translations',
/// at their 18th image). A reference that called every pixel an edge
/// fails a bound of mean `m` after `30 / (1 - m)` images.
pub const ALLOWANCE: f64 = 30.0;

/// A property's bound on the mean share of edge pixels in its images.
#[derive(Debug)]
pub struct EdgeBudget {
    /// Over the run, the mean of each image's share of edge pixels is at
    /// most this, plus [`ALLOWANCE`] images' worth.
    mean: f64,
    /// The sum of the shares so far, and the count of images.
    tally: Mutex<(f64, usize)>,
}

impl EdgeBudget {
    /// A budget whose images may be `mean` edge on average (a share, `0..=1`).
    pub const fn new(mean: f64) -> Self {
        Self {
            mean,
            tally: Mutex::new((0.0, 0)),
        }
    }

    /// Counts an image with `edges` edge pixels of `pixels` toward the
    /// budget; fails when the run's images are now over it. `what` names
    /// the image in the message.
    pub fn charge(&self, edges: usize, pixels: usize, what: &str) -> Result<(), TestCaseError> {
        let share = edges as f64 / pixels.max(1) as f64;
        let (sum, images) = {
            // A failed case's panic must not poison the run's later cases.
            let mut tally = self.tally.lock().unwrap_or_else(|e| e.into_inner());
            tally.0 += share;
            tally.1 += 1;
            *tally
        };
        prop_assert!(
            sum <= self.mean * images as f64 + ALLOWANCE,
            "{}: the {} images checked so far (this one {} of {} pixels) are on average {:.1}% \
             edge pixels, more than {}% + {} images' worth (a bound on the run: once over it, \
             every case fails, so the shrunk case below is only the last one counted)",
            what,
            images,
            edges,
            pixels,
            100.0 * sum / images as f64,
            100.0 * self.mean,
            ALLOWANCE
        );
        Ok(())
    }
}
