//! The responses of a GLA program's channels: the clean histories and the hats' columns, built
//! once a channel's rows are in (module docs of [`super`], "Rows" and "Hinge moment").

use super::{DROP, GlaIndex, GlaPoint, Gust, Knots};

/// The responses of the program's channels: the clean history and, once a channel has rows,
/// per schedule and hat shape (a knot's distances to its neighbours) the hat's at `t = 0`
/// (`hats[c][g][shape][m]`). A channel without rows needs no hats: its history under a
/// schedule is one forward response ([`Block::increments`]), so C_loads can watch every
/// station of the envelope and pay for the columns of the few that bind. A strip's hinge
/// channel keeps its hats only over the delays `-L..2 L` (`L` the last knot's sample), where
/// the rows of the schedule's span need them; a row later than that is evaluated from the
/// spectrum ([`TransferFunctions::hat_value`](crate::gust::response::TransferFunctions::hat_value)), and its histories always come from forward
/// responses (module docs, "Hinge moment").
pub(super) struct Responses {
    pub(super) channels: Vec<usize>,
    pub(super) clean: Vec<Vec<f64>>,
    pub(super) hats: Vec<Option<Vec<Vec<Vec<f64>>>>>,
    /// Per channel: the delay of its hats' first entry (`-L` for a span, 0 for the window).
    first_delay: Vec<isize>,
    /// The first hinge channel, and the last knot's sample `L`.
    pub(super) first_hinge: usize,
    last_knot: usize,
    /// The hat shapes' widths in samples.
    shapes: Vec<[usize; 2]>,
    /// Per free knot `k = 1..`, its shape and its sample (`[k - 1]`).
    pub(super) shape: Vec<(usize, usize)>,
    pub(super) samples: usize,
    pub(super) gradient_m: f64,
    pub(super) dt_s: f64,
}

impl Responses {
    pub(super) fn new(point: &GlaPoint, gust: &Gust, knots: &Knots) -> Self {
        let mut channels = vec![point.rbm_channel];
        channels.extend(point.monitors.iter().map(|mo| mo.channel));
        channels.extend(point.hinges.iter().map(|h| h.channel));
        let clean =
            point
                .transfer
                .channels_with(gust.gradient_m, gust.amplitude_m_s, None, &channels);
        let mut shapes: Vec<[usize; 2]> = Vec::new();
        let shape = (1..=knots.free())
            .map(|k| {
                let w = knots.widths(k);
                let id = shapes.iter().position(|&s| s == w).unwrap_or_else(|| {
                    shapes.push(w);
                    shapes.len() - 1
                });
                (id, knots.at[k])
            })
            .collect();
        let mut responses = Self {
            samples: clean[0].len(),
            hats: vec![None; channels.len()],
            first_delay: vec![0; channels.len()],
            first_hinge: 1 + point.monitors.len(),
            last_knot: *knots.at.last().unwrap_or(&0),
            channels,
            clean,
            shapes,
            shape,
            gradient_m: gust.gradient_m,
            dt_s: knots.dt_s,
        };
        responses.ensure(point, 0);
        responses
    }

    fn is_hinge(&self, c: usize) -> bool {
        c >= self.first_hinge
    }

    /// Channel `c`'s hats, built the first time it takes rows.
    pub(super) fn ensure(&mut self, point: &GlaPoint, c: usize) {
        if self.hats[c].is_some() {
            return;
        }
        let channel = self.channels[c];
        let dt_s = self.dt_s;
        let seconds = |w: [usize; 2]| w.map(|a| a as f64 * dt_s);
        let n = self.samples;
        let span = self.is_hinge(c).then(|| {
            let l = self.last_knot as isize;
            (-l, 3 * l.max(1))
        });
        self.first_delay[c] = span.map_or(0, |(first, _)| first);
        self.hats[c] = Some(
            (0..point.stations.count)
                .map(|g| {
                    self.shapes
                        .iter()
                        .map(|&w| {
                            let full = point.transfer.hat_response(
                                self.gradient_m,
                                g,
                                channel,
                                seconds(w),
                            );
                            match span {
                                None => full,
                                Some((first, len)) => (0..len)
                                    .map(|i| full[(first + i).rem_euclid(n as isize) as usize])
                                    .collect(),
                            }
                        })
                        .collect()
                })
                .collect(),
        );
    }

    /// Channel `c`'s hats (it has rows).
    pub(super) fn hats(&self, c: usize) -> &[Vec<Vec<f64>>] {
        self.hats[c]
            .as_deref()
            .expect("a channel's hats are built before its first row")
    }

    /// Whether channel `c`'s histories come from its hats (the whole window's).
    pub(super) fn watched(&self, c: usize) -> bool {
        self.hats[c].is_some() && !self.is_hinge(c)
    }

    /// The coefficients of channel `c` (index into `channels`) at sample `s` on the free knots.
    pub(super) fn terms(
        &self,
        point: &GlaPoint,
        index: &GlaIndex,
        (c, s): (usize, usize),
        scale: f64,
    ) -> Vec<(usize, f64)> {
        let n = self.samples;
        let hats = self.hats(c);
        let first = self.first_delay[c];
        let mut terms = Vec::with_capacity(index.n_schedules * index.free_knots);
        for (g, hats) in hats.iter().enumerate().take(index.n_schedules) {
            for k in 1..=index.free_knots {
                let (shape, at) = self.shape[k - 1];
                let y = &hats[shape];
                let delay = (s as isize - at as isize).rem_euclid(n as isize);
                let value = if first == 0 {
                    y[delay as usize]
                } else {
                    let signed = s as isize - at as isize;
                    match usize::try_from(signed - first).ok().and_then(|i| y.get(i)) {
                        Some(&v) => v,
                        None => point.transfer.hat_value(
                            self.gradient_m,
                            g,
                            self.channels[c],
                            self.shapes[shape].map(|a| a as f64 * self.dt_s),
                            delay as usize,
                        ),
                    }
                };
                terms.push((index.u(g, k), value * scale));
            }
        }
        let largest = terms.iter().fold(0.0_f64, |a, (_, v)| a.max(v.abs()));
        terms.retain(|(_, v)| v.abs() > DROP * largest);
        terms
    }

    /// Channel `c`'s increment over the clean history at every sample, for the knot values
    /// `x`, from its hats (the whole window's): the program's own columns.
    pub(super) fn controlled(&self, index: &GlaIndex, c: usize, x: &[f64]) -> Vec<f64> {
        let n = self.samples;
        let hats = self.hats(c);
        let mut y = self.clean[c].clone();
        for (g, hats) in hats.iter().enumerate().take(index.n_schedules) {
            for k in 1..=index.free_knots {
                let u = x[index.u(g, k)];
                if u == 0.0 {
                    continue;
                }
                let (shape, at) = self.shape[k - 1];
                let hat = &hats[shape];
                let shift = at % n;
                for (s, v) in y.iter_mut().enumerate() {
                    *v += u * hat[(s + n - shift) % n];
                }
            }
        }
        y
    }
}
