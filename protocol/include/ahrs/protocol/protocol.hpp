// Everything of the protocol library in one include.
#pragma once
#include "ahrs/protocol/cobs.hpp"
#include "ahrs/protocol/codec.hpp"
#include "ahrs/protocol/crc32c.hpp"
#include "ahrs/protocol/frame.hpp"
#include "ahrs/protocol/message.hpp"
#include "ahrs/protocol/registry.hpp"
#include "ahrs/protocol/session.hpp"
#include "ahrs/protocol/status.hpp"
#include "ahrs/protocol/types.hpp"
