#include "command_context.hpp"

#include <iostream>

namespace stallflutter {

namespace {
thread_local const CommandContext* g_context = nullptr;
}  // namespace

ScopedCommandContext::ScopedCommandContext(const CommandContext& context) : previous_(g_context) {
  g_context = &context;
}

ScopedCommandContext::~ScopedCommandContext() { g_context = previous_; }

const CommandContext* current_command_context() { return g_context; }

std::ostream& command_output() { return g_context != nullptr && g_context->output != nullptr ? *g_context->output : std::cout; }

std::function<bool()> command_stop() { return g_context != nullptr ? g_context->stop : std::function<bool()>{}; }

}  // namespace stallflutter
