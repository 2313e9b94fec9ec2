// proto/groundeye.dbc against the message table: every CAN ID of every message is
// declared with the DLC the codec sends, and its signals tile the frame without overlap.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "proto/generated/messages.hpp"

namespace ge::proto {
namespace {

struct DbcMessage {
  unsigned dlc = 0;
  unsigned bits_used = 0;
  std::uint64_t mask = 0;
  bool overlap = false;
  bool out_of_frame = false;
};

std::map<unsigned, DbcMessage> read_dbc(const std::string& path) {
  std::ifstream in(path);
  std::map<unsigned, DbcMessage> out;
  std::string line;
  DbcMessage* cur = nullptr;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "BO_") {
      unsigned id = 0;
      std::string name;
      unsigned dlc = 0;
      ls >> id >> name >> dlc;
      cur = &out[id];
      cur->dlc = dlc;
    } else if (tag == "SG_" && cur != nullptr) {
      std::string name, colon, layout;
      ls >> name >> colon >> layout;  // start|len@1+
      unsigned start = 0, len = 0;
      char bar = 0, at = 0;
      std::istringstream l2(layout);
      l2 >> start >> bar >> len >> at;
      for (unsigned b = start; b < start + len; ++b) {
        if (b >= 64 || b >= cur->dlc * 8) {
          cur->out_of_frame = true;
          continue;
        }
        if (cur->mask & (1ull << b)) cur->overlap = true;
        cur->mask |= 1ull << b;
      }
      cur->bits_used += len;
    }
  }
  return out;
}

TEST(Dbc, DeclaresEveryFrameOfEveryMessageWithItsDlc) {
  const auto dbc = read_dbc(GE_PROTO_DBC_PATH);
  ASSERT_FALSE(dbc.empty()) << "could not read " << GE_PROTO_DBC_PATH;
  std::size_t frames = 0;
  for (const auto& m : kMessageTable) {
    for (unsigned k = 0; k < m.can_frames; ++k) {
      const auto it = dbc.find(m.can_base_id + k);
      ASSERT_NE(it, dbc.end()) << m.name << " frame " << k;
      const unsigned want = static_cast<unsigned>(std::min<std::size_t>(8, m.payload_size - 8 * k));
      EXPECT_EQ(it->second.dlc, want) << m.name << " frame " << k;
      EXPECT_EQ(it->second.bits_used, want * 8)
          << m.name << " frame " << k << " not fully described";
      EXPECT_FALSE(it->second.overlap) << m.name << " frame " << k;
      EXPECT_FALSE(it->second.out_of_frame) << m.name << " frame " << k;
      ++frames;
    }
  }
  EXPECT_EQ(dbc.size(), frames) << "the DBC declares IDs the codec does not send";
}

}  // namespace
}  // namespace ge::proto
