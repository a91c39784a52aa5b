//! The raw iceoryx2 ring that carries the session's own transport load (BENCHMARKS.md,
//! "Lockstep ring"): the default session's six processes (node, pilot, fcs, allocation,
//! actuators, and the launcher's monitor), each with the session's ports on the standard
//! topics (one publish-subscribe and one event service per topic, a listener for every
//! subscriber, iceoryx2's service settings as `vtol-bus` makes them, queues of the session's
//! depth), the same six messages per step at their real sizes, every one signed by its
//! publisher and verified by each of its subscribers with the session's credentials
//! (HMAC-SHA256 over the message bytes, `vtol_bus::auth`), in the session's order (DESIGN.md,
//! "Data flow"). It does none of the bridges' own work: no validation, no sequence gate, no
//! Health accounting, no physics or control laws. Health (10 Hz a process) and SimControl
//! (none in this run) are left out: under 0.1 % of the messages.

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher as IoxPublisher;
use iceoryx2::port::subscriber::Subscriber as IoxSubscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSub;
use vtol_bus::auth::{self, Credentials, Signer, Tag, Verifier};
use vtol_bus::Iceoryx2Config;
use vtol_messages::topics::{self, publisher_id, Topic};
use vtol_messages::{
    AircraftState, ControlDemand, EffectorCommand, EffectorDemand, EffectorStatus, Loads, Message, PilotInput, Session, SimControl,
    TrimPoint,
};

use crate::{Hop, STOP, WARMUP};

/// The session's processes, the monitor last (it is the launcher's).
pub const PROCESSES: [&str; 6] = ["node", "pilot", "fcs", "allocation", "actuators", "monitor"];

/// The default session's receive-queue depth (`sessions/default.toml`).
const QUEUE_DEPTH: usize = 1024;
/// The node's loads are published every this many steps (the node's default).
const LOADS_EVERY: u64 = 10;
/// The longest batch sleep of the monitor (as the session's monitor).
const MAX_BATCH_SLEEP: Duration = Duration::from_millis(5);

type Svc = ipc_threadsafe::Service;

fn config() -> Iceoryx2Config {
    Iceoryx2Config { queue_depth: QUEUE_DEPTH, ..Iceoryx2Config::default() }
}

/// One process's iceoryx2 node, its credentials and session.
struct Ports {
    node: Node<Svc>,
    config: Iceoryx2Config,
    session: Session,
    process: String,
    credentials: Credentials,
}

impl Ports {
    fn pubsub<M: Message>(&self, topic: &Topic<M>) -> Hop<PubSub<Svc, M, Tag>> {
        let c = &self.config;
        Ok(self
            .node
            .service_builder(&ServiceName::new(topic.name())?)
            .publish_subscribe::<M>()
            .user_header::<Tag>()
            .max_publishers(c.max_publishers)
            .max_subscribers(c.max_subscribers)
            .max_nodes(c.max_publishers + c.max_subscribers)
            .subscriber_max_buffer_size(c.queue_depth)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()?)
    }

    fn event<M: Message>(&self, topic: &Topic<M>) -> Hop<iceoryx2::service::port_factory::event::PortFactory<Svc>> {
        let c = &self.config;
        Ok(self
            .node
            .service_builder(&ServiceName::new(topic.name())?)
            .event()
            .max_notifiers(c.max_publishers)
            .max_listeners(c.max_subscribers)
            .max_nodes(c.max_publishers + c.max_subscribers)
            .open_or_create()?)
    }

    /// A signed output that `subscribers` processes read (waited for before the first send).
    fn output<M: Message>(&self, topic: Topic<M>, subscribers: usize) -> Hop<Out<M>> {
        let service = self.pubsub(&topic)?;
        let publisher = service.publisher_builder().create()?;
        let notifier = self.event(&topic)?.notifier_builder().create()?;
        let mut msg = M::default();
        msg.header_mut().publisher_id = publisher_id(&self.process);
        Ok(Out { publisher, notifier, service, subscribers, signer: self.credentials.signer(), msg })
    }

    /// A verified input with its listener (every subscriber of the session has one).
    fn input<M: Message>(&self, topic: Topic<M>) -> Hop<In<M>> {
        let service = self.pubsub(&topic)?;
        let listener = self.event(&topic)?.listener_builder().create()?;
        let subscriber = service.subscriber_builder().buffer_size(self.config.queue_depth).create()?;
        let verifier = self.credentials.verifier(auth::topic_suffix(&self.session, topic.name()));
        Ok(In { subscriber, listener, verifier })
    }
}

struct Out<M: Message> {
    publisher: IoxPublisher<Svc, M, Tag>,
    notifier: Notifier<Svc>,
    service: PubSub<Svc, M, Tag>,
    subscribers: usize,
    signer: Signer,
    msg: M,
}

impl<M: Message> Out<M> {
    /// Signs the message of `step` and sends it, then notifies (as `vtol-bus` publishes).
    fn send(&mut self, step: u64) -> Hop<()> {
        self.msg.header_mut().step = step;
        self.msg.header_mut().sequence = self.msg.header().sequence.wrapping_add(1);
        let tag = self.msg.with_cdr(|cdr| self.signer.tag_parts(cdr));
        let mut sample = self.publisher.loan_uninit()?;
        *sample.user_header_mut() = tag;
        sample.write_payload(self.msg).send()?;
        self.notifier.notify()?;
        Ok(())
    }

    fn ready(&self) -> bool {
        self.service.dynamic_config().number_of_subscribers() >= self.subscribers
    }
}

struct In<M: Message> {
    subscriber: IoxSubscriber<Svc, M, Tag>,
    listener: Listener<Svc>,
    verifier: Verifier,
}

impl<M: Message> In<M> {
    /// The next queued message, its tag verified.
    fn try_next(&self) -> Hop<Option<M>> {
        let Some(sample) = self.subscriber.receive()? else { return Ok(None) };
        let (msg, tag) = (*sample.payload(), *sample.user_header());
        msg.with_cdr(|cdr| self.verifier.check_parts(msg.header().publisher_id, cdr, Some(&tag)))
            .map_err(|r| format!("a message refused: {r:?}"))?;
        Ok(Some(msg))
    }

    /// The step of the next message, blocked in the listener until it comes.
    fn wait(&self) -> Hop<u64> {
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(m) = self.try_next()? {
                return Ok(m.header().step);
            }
            if Instant::now() > deadline {
                return Err("nothing came within 20 s".into());
            }
            self.listener.timed_wait(|_| {}, Duration::from_millis(20))?;
        }
    }

    /// Takes every queued message; how many.
    fn drain(&self) -> Hop<usize> {
        let mut n = 0;
        while self.try_next()?.is_some() {
            n += 1;
        }
        Ok(n)
    }
}

/// Waits until every output has its subscribers (a message sent before would be lost).
fn until_subscribed(ready: impl Fn() -> bool) -> Hop<()> {
    let deadline = Instant::now() + Duration::from_secs(20);
    while !ready() {
        if Instant::now() > deadline {
            return Err("the ring's subscribers did not all come within 20 s".into());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    Ok(())
}

/// Process `PROCESSES[i]` of the ring of session `ring` (credentials in `credentials_dir`);
/// the node times `steps` steps and prints steps/s.
pub fn hop(ring: &str, i: usize, steps: u64, credentials_dir: &str) -> Hop<()> {
    let process = PROCESSES[i];
    let session = Session::new(ring)?;
    let credentials = Credentials::load(&std::path::Path::new(credentials_dir).join(format!("{process}.json")))?;
    let config = config();
    let node = NodeBuilder::new()
        .config(&Config::default())
        .name(&NodeName::new(&format!("vtol/{ring}/{process}"))?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()?;
    let p = Ports { node, config, session, process: process.to_string(), credentials };
    let s = &p.session;
    match process {
        "node" => {
            let (mut state, mut loads) = (p.output(topics::aircraft_state(s), 3)?, p.output::<Loads>(topics::loads(s), 0)?);
            let _trim = p.output::<TrimPoint>(topics::trim_point(s), 0)?;
            let (command, control) =
                (p.input::<EffectorCommand>(topics::effector_command(s))?, p.input::<SimControl>(topics::sim_control(s))?);
            until_subscribed(|| state.ready())?;
            let mut t0 = Instant::now();
            for k in 0..WARMUP + steps {
                if k == WARMUP {
                    t0 = Instant::now();
                }
                if k % LOADS_EVERY == 0 {
                    loads.send(k)?;
                }
                state.send(k)?;
                let back = command.wait()?;
                if back != k {
                    return Err(format!("node: step {k} came back as {back}").into());
                }
                control.drain()?;
            }
            let rate = steps as f64 / t0.elapsed().as_secs_f64();
            state.send(STOP)?;
            // Every process has passed the stop on when it comes back.
            command.wait()?;
            println!("{rate:.0}");
        }
        "pilot" => {
            let (state, trim) = (p.input::<AircraftState>(topics::aircraft_state(s))?, p.input::<TrimPoint>(topics::trim_point(s))?);
            let mut pilot = p.output::<PilotInput>(topics::pilot_input(s), 2)?;
            let _control = p.output::<SimControl>(topics::sim_control(s), 0)?;
            until_subscribed(|| pilot.ready())?;
            pass_on(
                || state.wait(),
                |k| {
                    trim.drain()?;
                    pilot.send(k)
                },
            )?;
        }
        "fcs" => {
            let trim = p.input::<TrimPoint>(topics::trim_point(s))?;
            let (state, pilot) = (p.input::<AircraftState>(topics::aircraft_state(s))?, p.input::<PilotInput>(topics::pilot_input(s))?);
            let mut demand = p.output::<ControlDemand>(topics::control_demand(s), 1)?;
            until_subscribed(|| demand.ready())?;
            // The pilot's input first (it answers the state), the state queued by then.
            pass_on(
                || pilot.wait(),
                |k| {
                    let of = state.wait()?;
                    if of != k {
                        return Err(format!("fcs: the pilot's step {k} beside the state of {of}").into());
                    }
                    trim.drain()?;
                    demand.send(k)
                },
            )?;
        }
        "allocation" => {
            let trim = p.input::<TrimPoint>(topics::trim_point(s))?;
            let (demand, status) =
                (p.input::<ControlDemand>(topics::control_demand(s))?, p.input::<EffectorStatus>(topics::effector_status(s))?);
            let mut out = p.output::<EffectorDemand>(topics::effector_demand(s), 2)?;
            until_subscribed(|| out.ready())?;
            // The actuators' status of the step before is queued by the time the demand comes.
            pass_on(
                || {
                    status.drain()?;
                    demand.wait()
                },
                |k| {
                    trim.drain()?;
                    out.send(k)
                },
            )?;
        }
        "actuators" => {
            let (trim, control) = (p.input::<TrimPoint>(topics::trim_point(s))?, p.input::<SimControl>(topics::sim_control(s))?);
            let demand = p.input::<EffectorDemand>(topics::effector_demand(s))?;
            let mut command = p.output::<EffectorCommand>(topics::effector_command(s), 1)?;
            let mut status = p.output::<EffectorStatus>(topics::effector_status(s), 2)?;
            let _ack = p.output::<SimControl>(topics::sim_control_ack(s), 0)?;
            until_subscribed(|| command.ready() && status.ready())?;
            // The status first, the command that wakes the node last (as the actuators bridge).
            pass_on(
                || demand.wait(),
                |k| {
                    trim.drain()?;
                    control.drain()?;
                    status.send(k)?;
                    command.send(k)
                },
            )?;
        }
        _ => monitor(&p)?,
    }
    Ok(())
}

/// A loop process: takes the step its primary input brings, handles it, until the stop.
fn pass_on(mut next: impl FnMut() -> Hop<u64>, mut handle: impl FnMut(u64) -> Hop<()>) -> Hop<()> {
    loop {
        let k = next()?;
        handle(k)?;
        if k == STOP {
            return Ok(());
        }
    }
}

/// The launcher's monitor: drains what it follows in batches (a wait for a state only when
/// none is queued, then a sleep adapted to stay under a quarter of the queue), as the
/// session's monitor reads the bus.
fn monitor(p: &Ports) -> Hop<()> {
    let s = &p.session;
    let state = p.input::<AircraftState>(topics::aircraft_state(s))?;
    let pilot = p.input::<PilotInput>(topics::pilot_input(s))?;
    let status = p.input::<EffectorStatus>(topics::effector_status(s))?;
    let demand = p.input::<EffectorDemand>(topics::effector_demand(s))?;
    let trim = p.input::<TrimPoint>(topics::trim_point(s))?;
    let mut sleep = MAX_BATCH_SLEEP / 4;
    let mut last = Instant::now();
    loop {
        status.drain()?;
        demand.drain()?;
        trim.drain()?;
        pilot.drain()?;
        let mut drained = 0;
        let mut stop = false;
        while let Some(m) = state.try_next()? {
            drained += 1;
            stop |= m.header.step == STOP;
        }
        if stop {
            return Ok(());
        }
        if drained == 0 {
            if last.elapsed() > Duration::from_secs(20) {
                return Err("monitor: no state within 20 s".into());
            }
            let _ = state.listener.timed_wait(|_| {}, Duration::from_millis(20))?;
            continue;
        }
        last = Instant::now();
        if drained * 4 > QUEUE_DEPTH {
            sleep /= 2;
        } else if drained * 16 < QUEUE_DEPTH {
            sleep = (sleep * 2).clamp(Duration::from_micros(100), MAX_BATCH_SLEEP);
        }
        std::thread::sleep(sleep);
    }
}
