//! Message statistics of a run over zenoh, kept by every process and merged by the world.

use serde::{Deserialize, Serialize};

/// Message statistics of a run, over the world and every robot process.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MessageStats {
    /// Messages published.
    pub sent: u64,
    /// Valid messages received (repeats included).
    pub received: u64,
    /// Received messages discarded as lost (`drop`).
    pub dropped: u64,
    /// Received messages rejected as malformed or foreign.
    pub rejected: u64,
    /// Updates that went on without a message due (a plan or a control), using the last plan.
    pub late: u64,
    /// Robot processes killed and restarted.
    pub restarts: u64,
    /// Mean latency from publication to receipt (the added delay included), ms.
    pub latency_mean_ms: f64,
    /// Largest latency, ms.
    pub latency_max_ms: f64,
}

impl MessageStats {
    /// Counts one valid message received `latency_ms` after its publication.
    pub(super) fn received(&mut self, latency_ms: f64) {
        self.received += 1;
        self.latency_mean_ms += (latency_ms - self.latency_mean_ms) / self.received as f64;
        self.latency_max_ms = self.latency_max_ms.max(latency_ms);
    }

    /// The statistics of two processes together.
    pub(super) fn merge(&mut self, o: &Self) {
        let n = self.received + o.received;
        if n > 0 {
            self.latency_mean_ms = (self.latency_mean_ms * self.received as f64
                + o.latency_mean_ms * o.received as f64)
                / n as f64;
        }
        self.sent += o.sent;
        self.received = n;
        self.dropped += o.dropped;
        self.rejected += o.rejected;
        self.late += o.late;
        self.restarts += o.restarts;
        self.latency_max_ms = self.latency_max_ms.max(o.latency_max_ms);
    }
}
