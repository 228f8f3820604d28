<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<catalog xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog" prefer="public">
    <uri id="affordnav TBox" name="https://w3id.org/affordnav/affordnav.owl" uri="../../ontology/affordnav.owl" />
    <uri id="affordnav TBox version" name="https://w3id.org/affordnav/0.1.0/affordnav.owl" uri="../../ontology/affordnav.owl" />
</catalog>
