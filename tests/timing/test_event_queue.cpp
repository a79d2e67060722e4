#include <gtest/gtest.h>

#include "ftsim/timing/event_queue.h"

namespace ftsim::timing {
namespace {

TEST(Tick, SecondsRoundTrip) {
  EXPECT_EQ(Tick::fromSeconds(1.5).nanoseconds(), 1'500'000'000);
  EXPECT_DOUBLE_EQ(Tick::fromSeconds(0.000104).seconds(), 0.000104);
  EXPECT_LT(Tick::fromSeconds(1), Tick::fromSeconds(2));
  EXPECT_EQ(Tick::fromSeconds(1) + Tick::fromSeconds(2), Tick::fromSeconds(3));
}

TEST(EventQueue, OrdersByTimeThenPriorityThenFifo) {
  EventQueue q;
  std::vector<std::string> order;
  auto rec = [&](std::string s) { return [&order, s] { order.push_back(s); }; };
  q.schedule(Tick::fromSeconds(2), EventPriority::kDispatch, rec("t2"));
  q.schedule(Tick::fromSeconds(1), EventPriority::kDeadline, rec("t1-deadline"));
  q.schedule(Tick::fromSeconds(1), EventPriority::kVote, rec("t1-vote-a"));
  q.schedule(Tick::fromSeconds(1), EventPriority::kTransferDone, rec("t1-transfer"));
  q.schedule(Tick::fromSeconds(1), EventPriority::kVote, rec("t1-vote-b"));
  q.schedule(Tick::fromSeconds(1), EventPriority::kVote, rec("t1-vote-c"));
  EXPECT_EQ(q.run(), Tick::fromSeconds(2));
  EXPECT_EQ(order, (std::vector<std::string>{"t1-transfer", "t1-vote-a", "t1-vote-b", "t1-vote-c",
                                             "t1-deadline", "t2"}));
  EXPECT_EQ(q.executed(), 6u);
}

TEST(EventQueue, CallbacksScheduleRelativeToNow) {
  EventQueue q;
  Tick seen;
  q.schedule(Tick::fromSeconds(1), EventPriority::kDispatch, [&] {
    q.scheduleIn(Tick::fromSeconds(0.5), EventPriority::kComputeDone, [&] { seen = q.now(); });
  });
  q.run();
  EXPECT_EQ(seen, Tick::fromSeconds(1.5));
}

TEST(EventQueueDeathTest, NeverSchedulesInThePast) {
  EventQueue q;
  q.schedule(Tick::fromSeconds(5), EventPriority::kDispatch, [] {});
  q.run();
  EXPECT_DEATH(q.schedule(Tick::fromSeconds(4), EventPriority::kDispatch, [] {}),
               "event scheduled in the past");
}

}  // namespace
}  // namespace ftsim::timing
