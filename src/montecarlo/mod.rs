//! Batched Monte Carlo rollouts: thousands of randomized runs of one scenario stepped
//! together as the copies of one batched pipeline, on either batched backend. A rollout is a
//! function of the scenario, the seed and its index alone (its draws are named, [`draw`]), so
//! the same rollout comes out of any batch size, shard, thread count or backend; its metrics
//! are accumulated on the backend ([`run`]), written as a row ([`row`]), and folded into the
//! study's statistics ([`summary`]), and written out or merged from shards ([`results`]).

pub mod draw;
pub mod keep;
pub mod page;
pub mod replay;
pub mod results;
pub mod row;
pub mod run;
pub mod summary;

pub use keep::KeptRun;
pub use replay::worst;
pub use results::Results;
pub use row::Row;
pub use run::{Study, PIECE};
pub use summary::{Identity, Statistics, Summary};
