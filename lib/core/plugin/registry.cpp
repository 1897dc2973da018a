#include <facerelight/error.h>
#include <facerelight/plugin.h>

namespace facerelight {

CommandContext::CommandContext(Session& session, std::vector<std::shared_ptr<Image>>& stack,
                               const Options& options, const std::vector<std::string>& args,
                               FrameInfo frame)
    : m_session(session), m_stack(stack), m_options(options), m_args(args), m_frame(frame)
{
}

std::shared_ptr<Image> CommandContext::pop()
{
    if (m_stack.empty())
        throw Error("--" + m_options.command() + " needs an image, but none was given before it");
    auto img = m_stack.back();
    m_stack.pop_back();
    return img;
}

Image& CommandContext::top()
{
    if (m_stack.empty())
        throw Error("--" + m_options.command() + " needs an image, but none was given before it");
    return *m_stack.back();
}

void CommandContext::push(std::shared_ptr<Image> image)
{
    m_stack.push_back(std::move(image));
}

void CommandRegistry::add_invoker(CommandSpec spec, CommandInvoker invoke)
{
    if (find(spec.name))
        throw Error("command --" + spec.name + " is registered twice (plugin " + m_current_plugin +
                    ")");
    m_commands.push_back({std::move(spec), invoke, m_current_plugin});
}

const RegisteredCommand* CommandRegistry::find(const std::string& name) const
{
    for (const auto& c : m_commands)
        if (c.spec.name == name) return &c;
    return nullptr;
}

}  // namespace facerelight
