#include "message_ops.hpp"

namespace ahrs::protocol::test {
namespace {

template <class M>
std::vector<LayoutRow> layout_fn() {
  return layout_of<M>();
}

template <class M>
std::string encode_text_fn(const std::map<std::string, std::string>& in, Kind kind,
                           uint32_t session, uint32_t seq, EncodedFrame& out, Values& values) {
  M m{};
  Assign a(in);
  M::fields(a, m);
  if (!a.error.empty()) return a.error;
  values = values_of(m);
  const Status s = encode_message(m, kind, session, seq, out);
  return s == Status::ok ? "" : std::string("encode: ") + status_text(s);
}

template <class M>
Status decode_text_fn(const Frame& f, Values& values) {
  M m{};
  const Status s = decode_message(f, m);
  if (s == Status::ok) values = values_of(m);
  return s;
}

template <class M>
Status random_fn(Rng& r, Kind kind, uint32_t session, uint32_t seq, EncodedFrame& frame,
                 std::vector<uint8_t>& payload, Values& values) {
  const M m = random_message<M>(r);
  values = values_of(m);
  payload.assign(kMaxPayload, 0);
  size_t n = 0;
  const Status s = encode_payload(m, payload.data(), payload.size(), n);
  payload.resize(n);
  if (s != Status::ok) return s;
  return encode_message(m, kind, session, seq, frame);
}

template <class M>
DecodeError decode_payload_fn(const std::vector<uint8_t>& p) {
  M m{};
  DecodeError e;
  (void)decode_payload(p.data(), p.size(), m, &e);
  return e;
}

struct ValuesHandler {
  std::string* name;
  Values* values;
  FrameHeader* header;
  template <class M>
  void operator()(const M& m, const FrameHeader& h) {
    *name = M::kName;
    *values = values_of(m);
    *header = h;
  }
};

}  // namespace

const std::vector<MessageOps>& all_message_ops() {
  static const std::vector<MessageOps> ops = [] {
    std::vector<MessageOps> v;
    for_each_message([&]<class M>(M*) {
      v.push_back({M::kName, M::kType, M::kKinds, &layout_fn<M>, &encode_text_fn<M>,
                   &decode_text_fn<M>, &random_fn<M>, &decode_payload_fn<M>});
    });
    return v;
  }();
  return ops;
}

Status dispatch_values(const Frame& f, std::string& name, Values& values, FrameHeader& header) {
  ValuesHandler h{&name, &values, &header};
  return dispatch(f, h);
}

}  // namespace ahrs::protocol::test
