# plugins: the host command and one folder per plugin
