//! The zenoh session every process opens, and the timing constants of the protocol.

use crate::error::Error;
use std::time::Duration;
use zenoh::Wait;

/// A zenoh peer listening on `listen` and connected to `connect`, without multicast scouting.
pub(super) fn open(listen: &str, connect: Option<&str>) -> Result<zenoh::Session, Error> {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"peer\"").map_err(Error::zenoh)?;
    c.insert_json5("scouting/multicast/enabled", "false")
        .map_err(Error::zenoh)?;
    c.insert_json5("listen/endpoints", &format!("[\"{listen}\"]"))
        .map_err(Error::zenoh)?;
    if let Some(e) = connect {
        c.insert_json5("connect/endpoints", &format!("[\"{e}\"]"))
            .map_err(Error::zenoh)?;
    }
    zenoh::open(c).wait().map_err(Error::zenoh)
}

/// A subscriber that queues its samples.
pub(super) type Sub =
    zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// How often an unanswered message is published again (a late joiner, a lost declaration).
pub(super) const REPEAT: Duration = Duration::from_millis(100);

/// How long a lockstep update waits for a message due before giving up.
pub(super) const PATIENCE: Duration = Duration::from_secs(120);
