"""What affordnav writes and answers: atomic files, explained OWL, pictures, SPARQL answers."""
