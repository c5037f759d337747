//! The paper's statements as data: every quantitative statement of Yu, Wang &
//! Ren (Figs. 4–7 and the conclusions) in one table ([`statements`]), how ours
//! is measured from the runs of each figure ([`observe`]) and one scoring rule
//! ([`score`]) that turns the paper's value and ours into a [`Verdict`]:
//! reproduced, the same trend, or not reproduced. `gearsweep paper` prints the
//! resulting [`Claim`]s; a calibration scores the same table.

pub mod calibrate;
pub mod causes;
pub mod fig4plan;
pub mod observe;
pub mod score;
pub mod statements;
pub mod table1;

pub use observe::{claims, observe, Evidence, Fig4Sweep, Observation, SingleRun, SweepRow};
pub use score::{score, Claim, Measured, PaperError, ScoreError, Verdict};
pub use statements::{statement, Measure, Statement, STATEMENTS};
