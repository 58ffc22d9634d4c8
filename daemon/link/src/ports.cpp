#include "ahrs/link/ports.hpp"

#include <libserialport.h>

#include <algorithm>
#include <stdexcept>

namespace ahrs::link {
namespace {

std::string text(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

const char* transport_name(sp_transport t) {
  switch (t) {
    case SP_TRANSPORT_USB: return "usb";
    case SP_TRANSPORT_BLUETOOTH: return "bluetooth";
    default: return "native";
  }
}

}  // namespace

std::vector<PortInfo> list_ports() {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    char* msg = sp_last_error_message();
    const std::string why = text(msg);
    sp_free_error_message(msg);
    throw Error(Fault::io, "cannot list serial ports: " + why);
  }
  std::vector<PortInfo> out;
  for (sp_port** p = ports; *p != nullptr; ++p) {
    PortInfo info;
    info.name = text(sp_get_port_name(*p));
    info.description = text(sp_get_port_description(*p));
    const sp_transport t = sp_get_port_transport(*p);
    info.transport = transport_name(t);
    info.usb = t == SP_TRANSPORT_USB;
    if (info.usb) {
      int vid = -1, pid = -1;
      if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
        info.vid = vid;
        info.pid = pid;
      }
      info.manufacturer = text(sp_get_port_usb_manufacturer(*p));
      info.product = text(sp_get_port_usb_product(*p));
      info.serial = text(sp_get_port_usb_serial(*p));
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  std::sort(out.begin(), out.end(),
            [](const PortInfo& a, const PortInfo& b) { return a.name < b.name; });
  return out;
}

}  // namespace ahrs::link
