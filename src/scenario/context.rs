//! The source a scenario file is checked against: errors that point at its line and key, and
//! the checks every table shares (vectors, robot indices, selections, pairs, cutoffs).

use std::ops::Range;

use nalgebra::DVector;
use toml::Spanned;

use super::schema::{Positive, Real, Selection};
use crate::error::{Error, Result};
use crate::leaves::Taper;

/// Builds errors that point at a line of the source text.
pub(super) struct Context<'a> {
    pub text: &'a str,
    pub source_name: &'a str,
}

impl Context<'_> {
    pub(super) fn line(&self, span: &Range<usize>) -> usize {
        self.text[..span.start.min(self.text.len())].matches('\n').count() + 1
    }

    pub(super) fn error(&self, span: &Range<usize>, key: &str, message: impl std::fmt::Display) -> Error {
        Error::Scenario {
            source_name: self.source_name.to_string(),
            message: format!("line {}: `{key}`: {message}", self.line(span)),
        }
    }

    pub(super) fn vector(&self, v: &Spanned<Vec<Real>>, key: &str, dim: usize) -> Result<DVector<f64>> {
        if v.get_ref().len() != dim {
            return Err(self.error(
                &v.span(),
                key,
                format!("expected {dim} coordinates (dim = {dim}), got {}", v.get_ref().len()),
            ));
        }
        Ok(DVector::from_iterator(dim, v.get_ref().iter().map(|r| r.0)))
    }

    pub(super) fn robot(&self, index: usize, span: &Range<usize>, key: &str, robots: usize) -> Result<usize> {
        if index >= robots {
            return Err(self.error(
                span,
                key,
                format!("robot index {index} out of range (robots are numbered 0 to {})", robots - 1),
            ));
        }
        Ok(index)
    }

    pub(super) fn robots(&self, selection: &Spanned<Selection<usize>>, key: &str, robots: usize) -> Result<Vec<usize>> {
        match selection.get_ref() {
            Selection::All => Ok((0..robots).collect()),
            Selection::List(list) => list.iter().map(|&r| self.robot(r, &selection.span(), key, robots)).collect(),
        }
    }

    pub(super) fn pairs(
        &self,
        pairs: &[[usize; 2]],
        span: &Range<usize>,
        key: &str,
        robots: usize,
    ) -> Result<Vec<[usize; 2]>> {
        pairs
            .iter()
            .map(|&[i, j]| {
                self.robot(i, span, key, robots)?;
                self.robot(j, span, key, robots)?;
                if i == j {
                    return Err(self.error(span, key, format!("pair [{i}, {j}] joins a robot to itself")));
                }
                Ok([i, j])
            })
            .collect()
    }

    /// The cutoff and taper of SPEC §3.2.1 on a map of scale `scale` (the `scale_key`):
    /// `cutoff` > scale, `0 < taper ≤ cutoff − scale`, `taper` by default `cutoff/4`.
    pub(super) fn taper(
        &self,
        cutoff: &Option<Spanned<Positive>>,
        taper: &Option<Spanned<Positive>>,
        scale: f64,
        scale_key: &str,
    ) -> Result<Option<Taper>> {
        let Some(cutoff) = cutoff else {
            return match taper {
                Some(t) => Err(self.error(&t.span(), "taper", "needs a `cutoff` in the same table")),
                None => Ok(None),
            };
        };
        let r_c = cutoff.get_ref().0;
        if r_c <= scale {
            return Err(self.error(&cutoff.span(), "cutoff", format!("must exceed {scale_key} = {scale}, got {r_c}")));
        }
        let room = r_c - scale;
        let h = match taper {
            Some(t) if t.get_ref().0 > room => {
                return Err(self.error(
                    &t.span(),
                    "taper",
                    format!("must be at most cutoff − {scale_key} = {room}, got {}", t.get_ref().0),
                ))
            }
            Some(t) => t.get_ref().0,
            None if r_c / 4.0 > room => {
                return Err(self.error(
                    &cutoff.span(),
                    "cutoff",
                    format!(
                        "the default taper cutoff/4 = {} exceeds cutoff − {scale_key} = {room}: give `taper` or a larger cutoff",
                        r_c / 4.0
                    ),
                ))
            }
            None => r_c / 4.0,
        };
        Ok(Some(Taper::new(r_c, h, scale)))
    }

    /// Target lengths: as given, or the initial distances when omitted.
    pub(super) fn lengths(
        &self,
        given: Option<&Spanned<Vec<Positive>>>,
        edges: &Spanned<Vec<[usize; 2]>>,
        q: &DVector<f64>,
        dim: usize,
    ) -> Result<Vec<f64>> {
        match given {
            Some(l) if l.get_ref().len() != edges.get_ref().len() => Err(self.error(
                &l.span(),
                "lengths",
                format!("{} lengths for {} edges", l.get_ref().len(), edges.get_ref().len()),
            )),
            Some(l) => Ok(l.get_ref().iter().map(|p| p.0).collect()),
            None => edges
                .get_ref()
                .iter()
                .map(|&[i, j]| {
                    let rho = (q.rows(i * dim, dim) - q.rows(j * dim, dim)).norm();
                    if rho > 0.0 {
                        Ok(rho)
                    } else {
                        Err(self.error(
                            &edges.span(),
                            "edges",
                            format!("edge [{i}, {j}] has zero initial length; give `lengths`"),
                        ))
                    }
                })
                .collect(),
        }
    }
}
