"""The `graphrt` command line. Each subcommand lives in its own module and only calls the API."""
