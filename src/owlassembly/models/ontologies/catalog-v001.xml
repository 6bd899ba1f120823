<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- Protégé resolves owl:imports through this catalog when an ontology is opened from this folder. -->
<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">
    <uri id="owlassembly assembly ontology" name="http://owlassembly.org/ontology/assembly" uri="assembly.ttl"/>
    <uri id="owlassembly agenda ontology" name="http://owlassembly.org/ontology/agenda" uri="agenda.ttl"/>
    <uri id="owlassembly plan ontology" name="http://owlassembly.org/ontology/plan" uri="plan.ttl"/>
    <uri id="owlassembly SOMA bridge" name="http://owlassembly.org/ontology/soma-bridge" uri="soma-bridge.ttl"/>
</catalog>
