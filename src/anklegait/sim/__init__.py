"""Plant physics of the prosthesis (stands alone: imports only anklegait.errors/_extras)."""
