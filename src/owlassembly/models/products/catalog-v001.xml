<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- Protégé resolves owl:imports through this catalog when a product .ttl is opened from this folder. -->
<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">
    <uri id="owlassembly assembly ontology" name="http://owlassembly.org/ontology/assembly" uri="../ontologies/assembly.ttl"/>
    <uri id="owlassembly agenda ontology" name="http://owlassembly.org/ontology/agenda" uri="../ontologies/agenda.ttl"/>
</catalog>
