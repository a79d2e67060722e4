#include "ftsim/timing/event_queue.h"

namespace ftsim::timing {

void EventQueue::schedule(Tick when, EventPriority priority, Callback cb, std::string label) {
  FTSIM_CHECK(when >= now_, "event scheduled in the past");
  heap_.push(Event{when, priority, next_seq_++, std::move(cb), std::move(label)});
}

bool EventQueue::step() {
  if (heap_.empty()) return false;
  // Move the callback out before popping: it may schedule more events.
  Event ev = std::move(const_cast<Event&>(heap_.top()));
  heap_.pop();
  now_ = ev.when;
  ++executed_;
  ev.cb();
  return true;
}

bool EventQueue::runUntil(const std::function<bool()>& done) {
  while (!done())
    if (!step()) return false;
  return true;
}

Tick EventQueue::run() {
  while (step()) {
  }
  return now_;
}

}  // namespace ftsim::timing
