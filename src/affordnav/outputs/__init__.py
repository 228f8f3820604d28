"""What affordnav writes and answers: explained OWL, pictures, timelines, SPARQL answers, the
store of explained timesteps (the files themselves go through :mod:`affordnav.writing`)."""
