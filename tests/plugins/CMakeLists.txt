# tests of the plugins
